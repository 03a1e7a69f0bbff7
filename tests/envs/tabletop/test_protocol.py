"""The LERa drop protocol end to end: Oracle SR/GCR near the paper, reference hints reach the goal.

Expected Oracle numbers are derived here from the task table and the drop
rule alone (no simulator): each of the first three ``place`` calls drops with
probability 1/2; a dropped block lies on the table and the Oracle skips on;
later moves still stack onto a dropped support where it lies. Enumerating the
drop patterns gives each task's exact expected SR and GCR, and the variance of
the 100-scenario mean gives a 95% interval (normal approximation).

Finding: the paper's Oracle SR (19.00) fits this rule (expected 21.25 +- 7.7),
but its GCR (32.50) does not fit "skip the failed action and go on" (expected
49.17 +- 6.7): it fits "no goal progress after the first failed place"
(expected 34.17), which is what ``test_paper_gcr_fits_no_progress_after_first_drop``
records. The environment follows DESIGN.md (skip and go on).
"""

from __future__ import annotations

import itertools
import math
import re
from typing import Iterator

import pytest

from lera_flow.envs.tabletop import TASK_SPECS, TASKS, TabletopEnv
from lera_flow.schemas.plan import Action, Plan

PAPER_ORACLE_SR = 0.19
PAPER_ORACLE_GCR = 0.325
DROP_P = 0.5
DROP_PLACES = 3
RUNS = 10


def _below(supports: dict[str, str], block: str) -> list[str]:
    out, cur = [], supports.get(block)
    while cur is not None and cur != "table":
        out.append(cur)
        cur = supports.get(cur)
    return out


def oracle_goals(task_id: int, dropped: tuple[bool, ...], stop_at_drop: bool = False) -> list[bool]:
    """Which goal pairs hold after the Oracle runs the ground-truth plan with these drops."""
    spec = TASK_SPECS[task_id]
    supports = {f"{c} block": "table" for c in spec.blocks}
    for (obj, target), drop in zip(spec.moves, dropped + (False,) * len(spec.moves)):
        if drop and stop_at_drop:
            break
        supports.pop(obj)
        if drop:
            supports[obj] = "table"
            continue
        landing = target  # onto the top of whatever stack stands on the target
        while True:
            above = [b for b, s in supports.items() if s == landing]
            if not above:
                break
            landing = above[0]
        supports[obj] = landing
    return [g.support in _below(supports, g.obj) for g in spec.goals]


def expected_task(task_id: int, stop_at_drop: bool = False) -> tuple[float, float, float, float]:
    """(E[success], Var[success], E[GCR], Var[GCR]) of one episode of the task."""
    k = min(len(TASK_SPECS[task_id].moves), DROP_PLACES)
    es = es2 = eg = eg2 = 0.0
    for pattern in itertools.product((False, True), repeat=k):
        p = math.prod(DROP_P if d else 1 - DROP_P for d in pattern)
        goals = oracle_goals(task_id, pattern, stop_at_drop)
        s, g = float(all(goals)), sum(goals) / len(goals)
        es, es2, eg, eg2 = es + p * s, es2 + p * s * s, eg + p * g, eg2 + p * g * g
    return es, es2 - es * es, eg, eg2 - eg * eg


def expected_suite(stop_at_drop: bool = False) -> tuple[float, float, float, float]:
    """Mean and standard deviation of SR and GCR over 10 tasks x RUNS runs."""
    rows = [expected_task(t, stop_at_drop) for t in TASK_SPECS]
    n = len(rows) * RUNS
    sr = sum(r[0] for r in rows) / len(rows)
    gcr = sum(r[2] for r in rows) / len(rows)
    sd_sr = math.sqrt(sum(RUNS * r[1] for r in rows)) / n
    sd_gcr = math.sqrt(sum(RUNS * r[3] for r in rows)) / n
    return sr, sd_sr, gcr, sd_gcr


def test_expected_oracle_numbers_from_the_drop_rule() -> None:
    sr, sd_sr, gcr, sd_gcr = expected_suite()
    # SR: a task succeeds only if none of its first min(places, 3) places drops:
    # 1/2 (task 1), 1/4 (tasks 2, 3, 7, 9), 1/8 (tasks 4, 5, 6, 8, 10) -> 2.125 / 10
    assert sr == pytest.approx(0.2125)
    assert abs(PAPER_ORACLE_SR - sr) <= 1.96 * sd_sr  # the paper's SR is inside our 95% interval
    # GCR: independent pairs (tasks 1, 2, 5, 6, 7) each hold with probability 1/2;
    # a block stacked onto a dropped support still counts as on it.
    assert gcr == pytest.approx(59 / 120)


def test_paper_gcr_fits_no_progress_after_first_drop() -> None:
    sr, sd_sr, gcr, sd_gcr = expected_suite(stop_at_drop=True)
    assert sr == pytest.approx(0.2125)
    assert abs(PAPER_ORACLE_GCR - gcr) <= 1.96 * sd_gcr
    skip_gcr, skip_sd = expected_suite()[2:]
    assert abs(PAPER_ORACLE_GCR - skip_gcr) > 1.96 * skip_sd


@pytest.fixture(scope="module")
def env() -> Iterator[TabletopEnv]:
    e = TabletopEnv()
    yield e
    e.close()


@pytest.mark.slow
def test_oracle_over_100_scenarios_matches_the_protocol(env: TabletopEnv) -> None:
    successes, gcrs = [], []
    for task in TASKS:
        for run in range(RUNS):
            env.reset(task.task_id, run)
            dropped = []
            for action in task.plan:  # the Oracle: failed actions are skipped
                outcome = env.execute(action)
                if action.name == "place":
                    dropped.append("dropped" in outcome.message)
            assert not any(dropped[DROP_PLACES:])
            status = [s.satisfied for s in env.goal_status()]
            # physics agrees with the symbolic protocol, scenario by scenario
            assert status == oracle_goals(task.task_id, tuple(dropped[:DROP_PLACES])), (task.task_id, run)
            successes.append(all(status))
            gcrs.append(sum(status) / len(status))
    sr, sd_sr, gcr, sd_gcr = expected_suite()
    measured_sr = sum(successes) / len(successes)
    measured_gcr = sum(gcrs) / len(gcrs)
    assert abs(measured_sr - sr) <= 1.96 * sd_sr, measured_sr
    assert abs(measured_gcr - gcr) <= 1.96 * sd_gcr, measured_gcr
    # measured vs the paper: two independent 100-scenario samples of the same SR
    assert abs(measured_sr - PAPER_ORACLE_SR) <= 1.96 * sd_sr * math.sqrt(2), measured_sr


_CALL = re.compile(r"^(\w+)\((?:'([^']*)')?\)$")


def parse_hint(text: str) -> Action:
    m = _CALL.match(text)
    assert m, text
    return Action.of(m.group(1), *([m.group(2)] if m.group(2) else []))


@pytest.mark.parametrize("task", TASKS, ids=lambda t: f"task{t.task_id}")
def test_reference_plan_from_a_post_drop_state_reaches_every_goal(task) -> None:
    env = TabletopEnv(drop_probability=1.0)
    try:
        for run in range(2):
            env.drops = True
            env.reset(task.task_id, run)
            plan = list(task.plan)
            for i, action in enumerate(plan):
                outcome = env.execute(action)
                if not outcome.success:
                    break
            assert action.name == "place" and "dropped" in outcome.message
            hints = env.reference_hints(action, Plan.of(plan[i:]))
            assert "dropped" in hints.failure
            assert "the gripper is empty" in hints.facts
            env.drops = False  # isolate the hint plan from further drops
            for text in hints.plan:
                step = parse_hint(text)
                result = env.execute(step)
                assert result.success, (task.task_id, run, text, result.message)
            assert hints.plan[-1] == "done()"
            assert all(s.satisfied for s in env.goal_status())
    finally:
        env.close()


def test_reference_plan_after_a_correct_placement_was_undone() -> None:
    env = TabletopEnv(drops=False)
    try:
        task = env.reset(3, 0)
        for action in task.plan[:4]:
            assert env.execute(action).success  # cyan in the red bowl
        # a later mistake: the cyan block is taken out again and put on the gray block
        assert env.execute(Action.of("pick", "cyan block")).success
        assert env.execute(Action.of("place", "gray block")).success
        hints = env.reference_hints(None, Plan.of(task.plan.actions[4:]))
        assert hints.failure == ""
        assert "the cyan block is on the gray block" in hints.facts
        for text in hints.plan:
            assert env.execute(parse_hint(text)).success, text
        assert all(s.satisfied for s in env.goal_status())
    finally:
        env.close()


@pytest.mark.slow
def test_replanning_with_reference_hints_solves_the_suite(env: TabletopEnv) -> None:
    """Execute -> on failure replace the plan by the hints (at most 5 times): all succeed.

    Runs 0-4 of every task (the agent's own test covers all 100 through the pipeline).
    """
    successes = 0
    for task in TASKS:
        for run in range(5):
            env.reset(task.task_id, run)
            plan, i, replans, done = list(task.plan), 0, 0, False
            while i < len(plan):
                outcome = env.execute(plan[i])
                if outcome.success:
                    if plan[i].name == "done":
                        done = True
                        break
                    i += 1
                    continue
                if replans == 5:
                    break
                replans += 1
                hints = env.reference_hints(plan[i], Plan.of(plan[i:]))
                plan, i = [parse_hint(t) for t in hints.plan], 0
            successes += done
    assert successes == 50


def test_reference_hints_after_a_flipped_verdict_continue_from_the_true_state() -> None:
    env = TabletopEnv(drops=False)
    try:
        task = env.reset(2, 0)
        pick = task.plan[1]
        for action in task.plan[:2]:
            assert env.execute(action).success
        # the agent's imperfect checker called the successful pick a failure
        hints = env.reference_hints(pick, Plan.of(task.plan.actions[1:]))
        assert "actually succeeded" in hints.failure
        assert "the gripper holds the blue block" in hints.facts
        assert hints.plan[:2] == ("locate('blue bowl')", "place('blue bowl')")
        for text in hints.plan:
            assert env.execute(parse_hint(text)).success, text
        assert all(s.satisfied for s in env.goal_status())
    finally:
        env.close()
