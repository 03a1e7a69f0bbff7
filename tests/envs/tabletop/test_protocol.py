"""The LERa drop protocol end to end: the Oracle row of Table I, and reference hints reach the goal.

The Oracle's expected numbers are derived here from the task table and the
drop rule alone (no simulator). The rule (official code, ``PyBulletExps``):
each of the first three ``place`` calls of an episode drops the held block
with probability 1/2, and the Oracle (replanning off) *stops at the first
reported failure*. Every task's ground-truth plan has one place per goal
pair, each satisfying its own pair, so a task with k places ends with
``j - 1`` of its k pairs when the first drop hits place j (j <= 3), and with
all k when none of the first ``min(k, 3)`` places drops:

- SR: P(no drop) = 1/2 (task 1), 1/4 (tasks 2, 3, 7, 9), 1/8 (tasks 4, 5, 6,
  8, 10): (1/2 + 4/4 + 5/8) / 10 = 21.25%.
- GCR: k=1: 1/2; k=2: 1/4 * 1/2 + 1/4 = 3/8; k=3: 1/4 * 1/3 + 1/8 * 2/3 + 1/8
  = 7/24; k=4 (task 8): 1/4 * 1/4 + 1/8 * 2/4 + 1/8 = 1/4. Mean over the
  tasks: (1/2 + 4 * 3/8 + 4 * 7/24 + 1/4) / 10 = 41/120 = 34.17%.
- The 95% interval of the 100-scenario mean (10 runs per task, tasks
  weighted equally) is +- 1.96 * sqrt(sum_t Var_t / 10) / 10, with Var_t the
  per-episode variance of task t enumerated over the drop patterns.

Skipping a failed action instead (the paper's wording, ``--agent-opt
oracle_policy=skip``) keeps SR at 21.25% but gives a GCR of 49.17%, far from
the paper's 32.50: Table I's Oracle row comes from the stopping rule.
"""

from __future__ import annotations

import itertools
import math
import re
from typing import Iterator

import pytest

from lera_flow.agent.checker import Checker
from tests.agent.runs import runtime
from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.agent.loop import Agent, LoopResult
from lera_flow.envs.tabletop import TASK_SPECS, TASKS, TabletopEnv, TabletopOptions
from lera_flow.envs.tabletop.env import DropRecord
from lera_flow.envs.tabletop.grasp import GRASP_TOLERANCE_XY
from lera_flow.evaluation.metrics import macro_metrics
from lera_flow.option_assignments import parse_assignments
from lera_flow.pipeline.result import ReplanInputs, ReplanResult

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


def oracle_goals(task_id: int, dropped: tuple[bool, ...], stop_at_drop: bool = True) -> list[bool]:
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


def expected_task(task_id: int, stop_at_drop: bool = True) -> tuple[float, float, float, float]:
    """(E[success], Var[success], E[GCR], Var[GCR]) of one episode of the task."""
    k = min(len(TASK_SPECS[task_id].moves), DROP_PLACES)
    es = es2 = eg = eg2 = 0.0
    for pattern in itertools.product((False, True), repeat=k):
        p = math.prod(DROP_P if d else 1 - DROP_P for d in pattern)
        goals = oracle_goals(task_id, pattern, stop_at_drop)
        s, g = float(all(goals)), sum(goals) / len(goals)
        es, es2, eg, eg2 = es + p * s, es2 + p * s * s, eg + p * g, eg2 + p * g * g
    return es, es2 - es * es, eg, eg2 - eg * eg


def expected_suite(stop_at_drop: bool = True) -> tuple[float, float, float, float]:
    """Mean and standard deviation of SR and GCR over 10 tasks x RUNS runs."""
    rows = [expected_task(t, stop_at_drop) for t in TASK_SPECS]
    n = len(rows) * RUNS
    sr = sum(r[0] for r in rows) / len(rows)
    gcr = sum(r[2] for r in rows) / len(rows)
    sd_sr = math.sqrt(sum(RUNS * r[1] for r in rows)) / n
    sd_gcr = math.sqrt(sum(RUNS * r[3] for r in rows)) / n
    return sr, sd_sr, gcr, sd_gcr


def test_expected_oracle_numbers_from_the_stopping_rule() -> None:
    sr, sd_sr, gcr, sd_gcr = expected_suite()
    assert sr == pytest.approx(0.2125)
    assert gcr == pytest.approx(41 / 120)  # 34.17%
    # the paper's Oracle row is inside the 95% interval of the official rule ...
    assert abs(PAPER_ORACLE_SR - sr) <= 1.96 * sd_sr
    assert abs(PAPER_ORACLE_GCR - gcr) <= 1.96 * sd_gcr


def test_skipping_failed_actions_does_not_fit_the_papers_gcr() -> None:
    sr, _, skip_gcr, skip_sd = expected_suite(stop_at_drop=False)
    assert sr == pytest.approx(0.2125)
    assert skip_gcr == pytest.approx(59 / 120)  # 49.17%: a block stacked onto a dropped support counts
    assert abs(PAPER_ORACLE_GCR - skip_gcr) > 1.96 * skip_sd


@pytest.fixture(scope="module")
def env() -> Iterator[TabletopEnv]:
    e = TabletopEnv()
    yield e
    e.close()


@pytest.fixture(scope="module")
def oracle_records() -> list:
    """The Oracle (``--pipeline none``, the tabletop's default policy: stop) over all 100 scenarios."""
    oracle = runtime("tabletop", pipelines=["none"])
    return [oracle.run(("none", "reference", t.task_id, r)) for t in TASKS for r in range(RUNS)]


@pytest.mark.slow
def test_oracle_row_matches_the_official_protocol(oracle_records: list) -> None:
    sr, sd_sr, gcr, sd_gcr = expected_suite()
    for record in oracle_records:
        drops = tuple(s.fault == "drop" for s in record.steps if s.action.name == "place")
        assert record.settings["oracle_policy"] == "stop"
        assert not any(drops[DROP_PLACES:])
        assert record.steps[-1].action.name == "done" or record.end_reason == "oracle_stopped"
        # physics agrees with the symbolic rule, scenario by scenario
        status = [g.satisfied for g in record.goals]
        assert status == oracle_goals(record.task, drops[:DROP_PLACES]), (record.task, record.run)
    metrics = macro_metrics(oracle_records)
    assert abs(metrics.SR.value / 100 - sr) <= 1.96 * sd_sr, metrics.SR
    assert abs(metrics.GCR.value / 100 - gcr) <= 1.96 * sd_gcr, metrics.GCR
    # the paper's 19.00 / 32.50 lie inside our bootstrap intervals
    assert metrics.SR.low <= 100 * PAPER_ORACLE_SR <= metrics.SR.high, metrics.SR
    assert metrics.GCR.low <= 100 * PAPER_ORACLE_GCR <= metrics.GCR.high, metrics.GCR


_CALL = re.compile(r"^(\w+)\((?:'([^']*)')?\)$")


def parse_hint(text: str) -> Action:
    m = _CALL.match(text)
    assert m, text
    return Action.of(m.group(1), *([m.group(2)] if m.group(2) else []))


@pytest.mark.parametrize("task", TASKS, ids=lambda t: f"task{t.task_id}")
def test_reference_plan_from_a_post_drop_state_reaches_every_goal(task) -> None:
    # the assisted grasp: every post-drop state can be repaired (with the friction grasp a drop
    # may land in its target or where no pick holds the block; the sweeps count those)
    env = TabletopEnv(drop_probability=1.0, grasp="assisted")
    try:
        for run in range(2):
            env.drops = True
            env.reset(task.task_id, run)
            plan = list(task.plan)
            for i, action in enumerate(plan):
                outcome = env.execute(action)
                if not outcome.success:
                    break
            assert action.name == "place" and outcome.fault == "drop"
            held = plan[i - 2].args[0]
            hints = env.reference_hints(action, Plan.of(plan[i:]))
            assert "dropped" in hints.failure
            assert "the gripper is empty" in hints.facts
            if math.dist(env.position(held), env.believed(held).position) > 0.01:  # it may bounce back
                assert f"the {held} has moved since it was last located" in hints.facts
            assert hints.plan[:2] == (f"locate('{held}')", f"pick('{held}')")  # re-locate first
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
    # the assisted grasp picks at the believed height, so a block can be taken off a stack (the
    # official, table-height friction pick takes the block below instead)
    env = TabletopEnv(drops=False, grasp="assisted")
    try:
        task = env.reset(3, 0)
        for action in task.plan[:4]:
            assert env.execute(action).success  # cyan in the red bowl
        # a later mistake: the cyan block is taken out again and put on the gray block
        for action in ("locate", "pick"):
            assert env.execute(Action.of(action, "cyan block")).success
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
                # hints always locate, so only a pick of a block no grasp can take where it lies is
                # reported wrongly (the official detector reports every pick as done)
                unheld = plan[i].name == "pick" and outcome.message.startswith(
                    ("the gripper could not hold", "cannot pick"))
                assert outcome.success == outcome.detected or unheld, (task.task_id, run, plan[i])
                if outcome.detected:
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
    # the friction grasp can leave a dropped block where no pick holds it (the paper's failure
    # cause), which no replanning repairs: the reference still solves at least 90 %
    assert successes >= 45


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


# -- locate matters: drops forced on the first place ---------------------------
FORCED_DROP = ["drop_probability=1", "drop_places=1"]  # as on the command line: --env-opt ...
LOCATE_RUNS = 3


class RepickDropped:
    """A scripted replanner: after a failed place, pick the block up again (locating it first or
    not) and place it on the same target, then go on with the rest of the old plan."""

    def __init__(self, *, locate: bool) -> None:
        self.locate = locate

    def __call__(self, inputs: ReplanInputs) -> ReplanResult:
        failed = inputs.failed_action
        assert failed is not None and failed.name == "place"
        held = [a for a in inputs.executed_actions if a.name == "pick"][-1].args[0]
        again = [Action.of("locate", held)] if self.locate else []
        again += [Action.of("pick", held), Action.of("locate", failed.args[0]), failed]
        return ReplanResult(pipeline="scripted", plan=Plan.of(again + list(inputs.remaining_plan.actions[1:])))


def forced_drop_episodes(replanner: RepickDropped) -> list[tuple[LoopResult, DropRecord]]:
    """Every task x LOCATE_RUNS runs with the first place forced to drop: (result, that drop)."""
    options = parse_assignments(FORCED_DROP, TabletopOptions, flag="--env-opt", owner="environment 'tabletop'")
    env = TabletopEnv(options)
    out = []
    try:
        for task in TASKS:
            for run in range(LOCATE_RUNS):
                agent = Agent(env, replanner=replanner, checker=Checker(0.0, task=task.task_id, run=run))
                result = agent.run(task.task_id, run)
                out.append((result, env.drop_log[0]))
    finally:
        env.close()
    return out


def _succeeded(result: LoopResult) -> bool:
    return all(g.satisfied for g in result.goals)


@pytest.mark.slow
def test_a_replanner_that_does_not_relocate_the_dropped_block_fails() -> None:
    episodes = forced_drop_episodes(RepickDropped(locate=False))
    moved = [(r, d) for r, d in episodes if math.dist(d.landed[:2], d.believed[:2]) > GRASP_TOLERANCE_XY]
    # a block can bounce back to where it was located (then even a stale pick grasps it); rarely
    assert len(moved) >= len(episodes) - 2
    for result, drop in moved:
        assert not _succeeded(result), (result.task.task_id, drop)
        assert result.end_reason == "replan_limit"
        repicks = [s for s in result.steps if s.action == Action.of("pick", drop.block)][1:]
        # each stale pick grasps nothing: the official checker reports it OK, the record says failed
        assert len(repicks) == 5
        assert all(s.reported_success and s.checker_success and not s.true_success for s in repicks)


@pytest.mark.slow
def test_the_same_replanner_with_the_locate_succeeds_every_time() -> None:
    episodes = forced_drop_episodes(RepickDropped(locate=True))
    assert len(episodes) == len(TASKS) * LOCATE_RUNS
    for result, drop in episodes:
        assert _succeeded(result), (result.task.task_id, drop, result.failure_message)
        assert len(result.replans) == 1
        assert all(s.true_success == s.reported_success for s in result.steps)
