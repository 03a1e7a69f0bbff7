"""The environments of a process, lent to its concurrent episodes through leases.

Each episode gets a ``Lease`` that looks like an ``Environment``. A lease
holds its environment while its episode steps and lets go around a slow model
call (``released()``). ``SharedEnvironment`` keeps a pool of up to ``size``
environments (more are built by ``spawn`` while every one is claimed): an
episode that has one to itself never has to set it up again. When episodes
outnumber the pool, they share: a lease that takes an environment back after
another episode used it resets to its scenario and replays its executed
actions (environments are deterministic given (task, run) and the actions),
so the episode goes on exactly where it was.
"""

from __future__ import annotations

import threading
from contextlib import contextmanager
from typing import Any, Callable, Iterator, Sequence

from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.envs.base import Environment, GoalStatus, Observation, StepOutcome, Task
from lera_flow.messages import ReferenceHints


class Simulator:
    """One environment of the pool, the lock its leases take turns with, and who claims it."""

    def __init__(self, env: Environment) -> None:
        self.env = env
        self.lock = threading.Lock()
        self.owner: Lease | None = None
        self.claims = 0
        """Unfinished leases bound to it (more than one: they share it and replay)."""


class SharedEnvironment:
    """The pool of one process's environments (see the module docstring)."""

    def __init__(self, env: Environment, *, spawn: Callable[[], Environment] | None = None,
                 size: int = 1) -> None:
        self.env = env
        """The first environment (the pool's facts: name, action schema, tasks)."""
        self._spawn = spawn
        self.size = max(1, size) if spawn is not None else 1
        self.simulators = [Simulator(env)]
        self._pool_lock = threading.Lock()
        self._replays = 0
        self._count_lock = threading.Lock()

    @property
    def replays(self) -> int:
        """How often a lease had to replay its actions (a measure of sharing)."""
        return self._replays

    def count_replay(self) -> None:
        with self._count_lock:
            self._replays += 1

    def lease(self) -> "Lease":
        return Lease(self, self._claim())

    def _claim(self) -> Simulator:
        """The least-claimed environment; a new one while every one is claimed and the pool may grow."""
        with self._pool_lock:
            simulator = min(self.simulators, key=lambda s: s.claims)
            if simulator.claims and len(self.simulators) < self.size:
                assert self._spawn is not None
                simulator = Simulator(self._spawn())
                self.simulators.append(simulator)
            simulator.claims += 1
            return simulator

    def unclaim(self, simulator: Simulator) -> None:
        with self._pool_lock:
            simulator.claims -= 1

    def close(self) -> None:
        for simulator in self.simulators:
            simulator.env.close()


class Lease:
    """An episode's view of a ``SharedEnvironment``: the ``Environment`` protocol plus
    ``released()`` (let others step during a slow call) and ``finish()``."""

    def __init__(self, shared: SharedEnvironment, simulator: Simulator) -> None:
        self._shared = shared
        self._simulator = simulator
        self._finished = False
        self._held = False
        self._scenario: tuple[int, int] | None = None
        self._executed: list[Action] = []

    def __getattr__(self, name: str) -> Any:  # name, info(), ...
        return getattr(self._simulator.env, name)

    # -- holding -----------------------------------------------------------
    def _take(self) -> Environment:
        """Hold the environment, positioned at this episode's state."""
        simulator = self._simulator
        if not self._held:
            simulator.lock.acquire()
            self._held = True
        if simulator.owner is not self and self._scenario is not None:
            simulator.env.reset(*self._scenario)
            for action in self._executed:
                simulator.env.execute(action)
            self._shared.count_replay()
        simulator.owner = self
        return simulator.env

    def _let_go(self) -> None:
        if self._held:
            self._held = False
            self._simulator.lock.release()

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
        if not self._finished:
            self._finished = True
            self._shared.unclaim(self._simulator)

    # -- the Environment protocol --------------------------------------------
    def tasks(self) -> Sequence[Task]:
        return self._simulator.env.tasks()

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
