"""One environment shared by the concurrent episodes of a process, through leases.

A PyBullet scene costs about 180 MB, so a worker cannot hold one per episode
in flight. ``SharedEnvironment`` lends its single environment to many
episodes: each gets a ``Lease`` that looks like an ``Environment``. A lease
holds the environment while its episode steps and lets go around a slow model
call (``released()``), so other episodes step meanwhile. When it takes the
environment back after another episode used it, it resets to its scenario and
replays its executed actions: environments are deterministic given (task, run)
and the actions, so the episode goes on exactly where it was.
"""

from __future__ import annotations

import threading
from contextlib import contextmanager
from typing import Any, Iterator, Sequence

from lera_flow.envs.base import Environment, GoalStatus, Observation, StepOutcome, Task
from lera_flow.messages import ReferenceHints
from lera_flow.schemas.plan import Action, Plan


class SharedEnvironment:
    """An environment and the lock its leases take turns with."""

    def __init__(self, env: Environment) -> None:
        self.env = env
        self.lock = threading.Lock()
        self.owner: Lease | None = None
        self.replays = 0
        """How often a lease had to replay its actions (a measure of interleaving)."""

    def lease(self) -> "Lease":
        return Lease(self)

    def close(self) -> None:
        self.env.close()


class Lease:
    """An episode's view of a ``SharedEnvironment``: the ``Environment`` protocol plus
    ``released()`` (let others step during a slow call) and ``finish()``."""

    def __init__(self, shared: SharedEnvironment) -> None:
        self._shared = shared
        self._held = False
        self._scenario: tuple[int, int] | None = None
        self._executed: list[Action] = []

    def __getattr__(self, name: str) -> Any:  # name, action_schema, text_observations, ...
        return getattr(self._shared.env, name)

    # -- holding -----------------------------------------------------------
    def _take(self) -> Environment:
        """Hold the environment, positioned at this episode's state."""
        shared = self._shared
        if not self._held:
            shared.lock.acquire()
            self._held = True
        if shared.owner is not self and self._scenario is not None:
            shared.env.reset(*self._scenario)
            for action in self._executed:
                shared.env.execute(action)
            shared.replays += 1
        shared.owner = self
        return shared.env

    def _let_go(self) -> None:
        if self._held:
            self._held = False
            self._shared.lock.release()

    @contextmanager
    def released(self) -> Iterator[None]:
        """Let other episodes use the environment for the duration of the block."""
        self._let_go()
        try:
            yield
        finally:
            pass  # taken back (and replayed if needed) by the next call that needs it

    def finish(self) -> None:
        """The episode is over: give the environment back for good."""
        self._let_go()

    # -- the Environment protocol --------------------------------------------
    def tasks(self) -> Sequence[Task]:
        return self._shared.env.tasks()

    def reset(self, task_id: int, run: int) -> Task:
        env = self._take()
        task = env.reset(task_id, run)
        self._scenario = (task_id, run)
        self._executed = []
        return task

    def execute(self, action: Action) -> StepOutcome:
        outcome = self._take().execute(action)
        self._executed.append(action)
        return outcome

    def goal_status(self) -> tuple[GoalStatus, ...]:
        return tuple(self._take().goal_status())

    def observe(self, *, image: bool) -> Observation:
        return self._take().observe(image=image)

    def reference_hints(self, failed_action: Action | None, remaining_plan: Plan) -> ReferenceHints:
        return self._take().reference_hints(failed_action, remaining_plan)

    def close(self) -> None:
        self.finish()
