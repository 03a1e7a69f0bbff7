"""EpisodeRecord: which replanning attempts resolved their failure (the paper's SRep)."""

from __future__ import annotations

from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.agent.records import EpisodeRecord, ReplanRecord, StepRecord
from lera_flow.pipeline.result import ReplanResult

PLACE = Action.of("place", "red bowl")
DONE = Action.of("done")


def step(index: int, plan: int, action: Action = PLACE, *, ok: bool = True, reported: bool | None = None,
         checker: bool | None = None, fault: str = "") -> StepRecord:
    reported = ok if reported is None else reported
    return StepRecord(index=index, plan_index=plan, action=action, true_success=ok, reported_success=reported,
                      checker_success=reported if checker is None else checker, fault=fault)


def replan(index: int, at: int, valid: bool = True) -> ReplanRecord:
    plan = Plan.of([PLACE, DONE]) if valid else None
    return ReplanRecord(index=index, step=at, failed_action=PLACE, old_plan=Plan.of([PLACE, DONE]),
                        new_plan=plan, result=ReplanResult(pipeline="p", plan=plan))


def record(steps: list[StepRecord], replans: list[ReplanRecord], success: bool) -> EpisodeRecord:
    return EpisodeRecord(env="e", task=1, run=0, seed=100, pipeline="p", model="m", instruction="i",
                         initial_plan=Plan.of([PLACE, DONE]), steps=tuple(steps), replans=tuple(replans),
                         goals_satisfied=int(success), goals_total=1, success=success, end_reason="done")


def test_an_attempt_whose_plan_reaches_a_successful_end_resolved_it() -> None:
    r = record([step(0, 0, ok=False, fault="drop"), step(1, 1), step(2, 1, DONE)], [replan(1, 0)], True)
    assert r.replans_resolved == 1


def test_a_new_drop_is_not_the_plans_fault_but_a_repeated_mistake_is() -> None:
    steps = [step(0, 0, ok=False, fault="drop"),
             step(1, 1, ok=False, fault="drop"),  # attempt 1: its plan was fine, a second drop hit it
             step(2, 2, ok=False),  # attempt 2: its plan failed by itself (e.g. a stale pick)
             step(3, 3), step(4, 3, DONE)]  # attempt 3: done
    r = record(steps, [replan(1, 0), replan(2, 1), replan(3, 2)], True)
    assert r.replans_resolved == 2


def test_a_checker_flip_is_not_the_plans_fault() -> None:
    steps = [step(0, 0, ok=False, fault="drop"), step(1, 1, checker=False), step(2, 2), step(3, 2, DONE)]
    assert record(steps, [replan(1, 0), replan(2, 1)], True).replans_resolved == 2


def test_an_invalid_plan_or_a_failed_episode_resolves_nothing() -> None:
    assert record([step(0, 0, ok=False, fault="drop")], [replan(1, 0, valid=False)], False).replans_resolved == 0
    failed_done = [step(0, 0, ok=False, fault="drop"), step(1, 1), step(2, 1, DONE, ok=False, reported=True)]
    assert record(failed_done, [replan(1, 0)], False).replans_resolved == 0
