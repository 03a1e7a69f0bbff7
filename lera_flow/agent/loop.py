"""The agent loop: execute the next action, check it, replan on failure.

``Agent`` talks to an ``Environment`` and to a *replanner* (a callable from
``ReplanInputs`` to ``ReplanResult``, normally a pipeline bound to a router).
Without a replanner it is the Oracle agent: after a reported failure it stops
(``oracle_policy="stop"``, the official LERa code) or skips the action
(``"skip"``, the paper's text).
Building the environment, pipeline and router for an episode is
``lera_flow.agent.episode``; this module only runs the loop.
"""

from __future__ import annotations

import time
from contextlib import nullcontext
from dataclasses import dataclass, field
from typing import Any, Callable

from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.agent.checker import Checker
from lera_flow.agent.lease import Lease
from lera_flow.agent.records import EndReason, ReplanRecord, StepRecord
from lera_flow.envs.base import Environment, GoalStatus, Task
from lera_flow.errors import SimulationError
from lera_flow.messages import Image, PrivilegedContext
from lera_flow.pipeline.pipeline_spec import FrameHistory
from lera_flow.pipeline.result import ReplanInputs, ReplanResult

Replanner = Callable[[ReplanInputs], ReplanResult]
FrameSink = Callable[[Image], None]


@dataclass
class LoopResult:
    """What one pass of the loop produced (the episode record adds identity)."""

    task: Task
    steps: list[StepRecord] = field(default_factory=list)
    replans: list[ReplanRecord] = field(default_factory=list)
    goals: tuple[GoalStatus, ...] = ()
    end_reason: EndReason = "plan_exhausted"
    failure_message: str = ""
    initial_frame_sha256: str | None = None


def _privileged(env: Environment, action: Action, remaining: Plan) -> PrivilegedContext:
    """The environment's truth at this replan, computed only if a privileged provider asks."""
    return PrivilegedContext(lambda: env.reference_hints(action, remaining))


def _released(env: Environment) -> Any:
    """``env.released()`` for a ``lera_flow.agent.lease.Lease``, else a no-op."""
    return env.released() if isinstance(env, Lease) else nullcontext()


class Agent:
    """Executes a task's ground-truth plan and repairs it through a replanner.

    ``uses_image``: the replanner is shown a frame at each replan (render it).
    Every replan carries the environment's privileged context, opaque and lazy:
    only the ``reference`` provider reads it (see ``PrivilegedContext``).
    ``save_frames``: also render and keep a frame after every step. Without it the
    Oracle still keeps the frame of its first reported failure (when frames are kept).
    ``oracle_policy``: without a replanner, ``stop`` at the first reported failure
    or ``skip`` the failed action and go on.
    ``frame_history``: the replanner reads ``input.images``; keep a frame of the
    start and of every step, and hand it the ones this asks for.
    ``text_observations``: the environment's trait; the replanner reads ``observe().text``.
    """

    def __init__(
        self,
        env: Environment,
        *,
        replanner: Replanner | None,
        checker: Checker,
        uses_image: bool = False,
        max_replans: int = 5,
        save_frames: bool = False,
        frame_sink: FrameSink | None = None,
        oracle_policy: str = "skip",
        frame_history: FrameHistory | None = None,
        text_observations: bool = False,
    ) -> None:
        if oracle_policy not in ("stop", "skip"):
            raise ValueError(f"oracle_policy must be 'stop' or 'skip', got {oracle_policy!r}")
        self.env = env
        self.replanner = replanner
        self.checker = checker
        self.uses_image = uses_image
        self.max_replans = max_replans
        self.save_frames = save_frames
        self.frame_sink = frame_sink
        self.oracle_policy = oracle_policy
        self.text_observations = text_observations
        self.frame_history = frame_history if replanner is not None else None

    def _frame(self, image: Image | None) -> str | None:
        if image is None:
            return None
        if self.frame_sink is not None:
            self.frame_sink(image)
        return image.sha256

    def run(self, task_id: int, run: int) -> LoopResult:
        """One episode. An environment that fails (``SimulationError``: an error, a
        timeout, a remote server gone) ends it with ``env_error``, steps so far kept."""
        started: list[LoopResult] = []
        try:
            return self._run(task_id, run, started)
        except SimulationError as exc:
            out = started[0] if started else LoopResult(task=Task(
                task_id=task_id, instruction="", objects=(), plan=Plan(), goals=()))
            out.end_reason = "env_error"
            out.failure_message = str(exc)
            return out

    def _run(self, task_id: int, run: int, started: list[LoopResult]) -> LoopResult:
        env = self.env
        task = env.reset(task_id, run)
        out = LoopResult(task=task)
        started.append(out)
        history: list[Image] = []
        keep_history = self.frame_history is not None
        if self.save_frames or keep_history:
            first = env.observe(image=True).image
            out.initial_frame_sha256 = self._frame(first)
            history += [first] if first is not None else []
        plan: Plan = task.plan
        plan_index = 0
        i = 0
        executed: list[Action] = []
        plan_start = 0  # index in ``executed`` where the current plan's actions begin
        while i < len(plan):
            action = plan[i]
            outcome = env.execute(action)
            believed = self.checker.verdict(outcome.detected)
            step_index = len(out.steps)
            failed = not believed
            replanning = (
                failed and self.replanner is not None and len(out.replans) < self.max_replans
            )
            observation = None
            oracle_first_failure = failed and self.replanner is None and not any(
                not s.checker_success for s in out.steps)  # what the report shows of an Oracle failure
            if self.save_frames or keep_history or (replanning and self.uses_image) or (
                    oracle_first_failure and self.frame_sink is not None):
                observation = env.observe(image=True)
            elif replanning:
                observation = env.observe(image=False)
            frame_sha = self._frame(observation.image) if observation is not None else None
            if keep_history and observation is not None and observation.image is not None:
                history.append(observation.image)
            out.steps.append(
                StepRecord(
                    index=step_index,
                    plan_index=plan_index,
                    action=action,
                    true_success=outcome.success,
                    reported_success=outcome.detected,
                    checker_success=believed,
                    fault=outcome.fault,
                    message=outcome.message,
                    skipped=failed and self.replanner is None and self.oracle_policy == "skip",
                    frame_sha256=frame_sha,
                )
            )
            if believed:
                executed.append(action)
                if action.name == "done":
                    out.end_reason = "done"
                    break
                i += 1
                continue
            if self.replanner is None:  # the Oracle
                if self.oracle_policy == "stop":
                    out.end_reason = "oracle_stopped"
                    out.failure_message = f"{action} was reported failed; the Oracle stops there"
                    break
                i += 1
                continue
            if not replanning:
                out.end_reason = "replan_limit"
                out.failure_message = (
                    f"{action} failed after {self.max_replans} replans (limit reached)"
                )
                break
            remaining = Plan(actions=plan.actions[i:])
            shown = self.frame_history.pick(history) if self.frame_history is not None else ()
            inputs = ReplanInputs(
                instruction=task.instruction,
                image=observation.image if observation is not None and self.uses_image else None,
                images=shown,
                observation=observation.text
                if observation is not None and self.text_observations
                else "",
                executed_actions=Plan(actions=tuple(executed)),
                executed_in_plan=Plan(actions=tuple(executed[plan_start:])),
                failed_action=action,
                remaining_plan=remaining,
                plan=plan,
                objects=task.vocabulary,
                privileged=_privileged(env, action, remaining),
            )
            started = time.perf_counter()
            with _released(env):  # a shared environment serves other episodes meanwhile
                result = self.replanner(inputs)
            out.replans.append(
                ReplanRecord(
                    index=len(out.replans) + 1,
                    step=step_index,
                    failed_action=action,
                    frame_sha256=frame_sha if self.uses_image or self.save_frames else None,
                    frames_sha256=tuple(f.sha256 for f in shown),
                    observation=inputs.observation,
                    old_plan=remaining,
                    new_plan=result.plan,
                    result=result,
                    latency_s=time.perf_counter() - started,
                )
            )
            if result.plan is None:
                failure = result.failure
                out.end_reason = failure.kind if failure is not None else "invalid_plan"
                out.failure_message = failure.message if failure is not None else "no plan returned"
                break
            plan = result.plan
            plan_index += 1
            plan_start = len(executed)
            i = 0
        out.goals = tuple(env.goal_status())
        return out
