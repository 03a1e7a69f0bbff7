"""SR / GCR / both SReps: definitions, bounds (hypothesis) and bootstrap intervals."""

from __future__ import annotations

import math
from dataclasses import dataclass

from hypothesis import given, settings
from hypothesis import strategies as st

from lera_flow.evaluation.metrics import (
    attempt_success_rate,
    goal_condition_rate,
    macro_metrics,
    replanning_success_rate,
    success_rate,
    task_metrics,
)


@dataclass(frozen=True)
class Ep:
    task: int
    success: bool
    goals_satisfied: int
    goals_total: int
    n_replans: int
    family: str = ""
    replans_resolved: int = 0

    @property
    def group(self) -> str:
        return self.family or str(self.task)


@st.composite
def episodes(draw) -> Ep:  # type: ignore[no-untyped-def]
    total = draw(st.integers(1, 4))
    success = draw(st.booleans())
    satisfied = total if success else draw(st.integers(0, total - 1))
    replans = draw(st.integers(0, 5))
    return Ep(task=draw(st.integers(1, 10)), success=success, goals_satisfied=satisfied,
              goals_total=total, n_replans=replans, replans_resolved=draw(st.integers(0, replans)))


def within(x: float | None, low: float = 0.0) -> bool:
    return x is None or low - 1e-9 <= x <= 100.0 + 1e-9


@settings(max_examples=150, deadline=None)
@given(st.lists(episodes(), max_size=40))
def test_metrics_stay_in_0_100(eps: list[Ep]) -> None:
    m = macro_metrics(eps, resamples=50)
    # the official SRep subtracts failed episodes that never replanned: it has no lower bound
    for est, low in ((m.SR, 0.0), (m.GCR, 0.0), (m.SRep_attempts, 0.0), (m.SRep, -math.inf)):
        assert within(est.value, low) and within(est.low, low) and within(est.high, low)
        if est.value is not None and est.low is not None:
            assert est.low - 1e-9 <= est.high
    for est in (success_rate(eps), goal_condition_rate(eps), attempt_success_rate(eps)):
        assert within(est)
    assert within(replanning_success_rate(eps), -math.inf)


@settings(max_examples=100, deadline=None)
@given(st.lists(episodes(), min_size=1, max_size=30))
def test_successful_episodes_have_gcr_100_and_sr_never_exceeds_gcr(eps: list[Ep]) -> None:
    wins = [e for e in eps if e.success]
    if wins:
        assert goal_condition_rate(wins) == 100.0
    assert success_rate(eps) <= goal_condition_rate(eps) + 1e-9


@settings(max_examples=100, deadline=None)
@given(st.lists(episodes(), min_size=1, max_size=30))
def test_srep_counts_only_episodes_that_replanned(eps: list[Ep]) -> None:
    replanned = [e for e in eps if e.n_replans >= 1]
    never = [Ep(e.task, e.success, e.goals_satisfied, e.goals_total, 0) for e in eps]
    assert replanning_success_rate(never) is None and attempt_success_rate(never) is None
    m = macro_metrics(never, resamples=20)
    assert m.SRep.value is None and m.SRep_attempts.value is None
    # adding successful episodes without replans changes neither SRep
    wins = [Ep(e.task, True, e.goals_total, e.goals_total, 0) for e in eps]
    assert replanning_success_rate(eps + wins) == replanning_success_rate(eps)
    assert attempt_success_rate(eps + never) == attempt_success_rate(replanned)
    # with every unreplanned episode a success, the official SRep is the replanned episodes' SR
    if replanned:
        assert replanning_success_rate(replanned + wins) == success_rate(replanned)


def test_definitions_on_a_hand_computed_example() -> None:
    eps = [
        # task 1: SR 50, GCR 50; official SRep (1 - 1) / 1 = 0; attempts 1/2 -> 50
        Ep(1, True, 1, 1, 0), Ep(1, False, 0, 1, 2, replans_resolved=1),
        # task 2: SR 33.3, GCR 50; official SRep (1 - 1) / 2 = 0 (the failed unreplanned
        # episode is subtracted as if it had succeeded); attempts (1/1 + 0/3) / 2 -> 50
        Ep(2, True, 2, 2, 1, replans_resolved=1), Ep(2, False, 1, 2, 3), Ep(2, False, 0, 2, 0),
        # task 3: nothing replanned: the official SRep counts it as 0, the paper's leaves it out
        Ep(3, True, 1, 1, 0),
    ]
    m = macro_metrics(eps)
    assert abs(m.SR.value - (50 + 100 / 3 + 100) / 3) < 1e-9
    assert abs(m.GCR.value - (50 + 50 + 100) / 3) < 1e-9
    assert abs(m.SRep.value - 0.0) < 1e-9
    assert abs(m.SRep_attempts.value - 50.0) < 1e-9
    assert m.replanned == 3 and m.episodes == 6
    per = task_metrics(eps)
    assert per["1"].SRep.value == 0.0 and per["2"].SRep.value == 0.0 and per["3"].SRep.value is None
    assert per["2"].SRep_attempts.value == 50.0


def test_official_srep_averages_over_every_task() -> None:
    # two tasks: one where both replanned episodes succeeded, one that never replanned
    eps = [Ep(1, True, 1, 1, 1, replans_resolved=1), Ep(1, True, 1, 1, 2, replans_resolved=1),
           Ep(2, True, 1, 1, 0), Ep(2, True, 1, 1, 0)]
    m = macro_metrics(eps)
    assert m.SRep.value == 50.0  # (100 + 0) / 2, as calc_metrics averages its tasks
    assert m.SRep_attempts.value == 75.0  # (1/1 + 1/2) / 2
    assert m.SRep_replanned.value == 100.0  # task 2 never replanned: n/a, left out
    assert m.SRep_replanned.low == m.SRep_replanned.high == 100.0  # every resample: 100 where defined
    per = task_metrics(eps)
    assert per["1"].SRep_replanned.value == 100.0 and per["2"].SRep_replanned.value is None


@settings(max_examples=100, deadline=None)
@given(st.lists(episodes(), min_size=1, max_size=30))
def test_srep_over_replanned_tasks_is_the_mean_of_the_defined_task_values(eps: list[Ep]) -> None:
    m = macro_metrics(eps, resamples=50)
    defined = [v.SRep.value for v in task_metrics(eps, resamples=10).values() if v.SRep.value is not None]
    if not defined:
        assert m.SRep_replanned.value is None
    else:
        assert abs(m.SRep_replanned.value - sum(defined) / len(defined)) < 1e-9


def test_bootstrap_is_seeded_and_covers_the_estimate() -> None:
    eps = [Ep(t, (t * 7 + r) % 3 == 0, 1 if (t * 7 + r) % 3 == 0 else 0, 1, r % 2)
           for t in range(1, 11) for r in range(10)]
    a, b = macro_metrics(eps, seed=3), macro_metrics(eps, seed=3)
    assert a == b
    assert a.SR.low < a.SR.value < a.SR.high
    assert macro_metrics(eps, seed=4) != a  # another seed resamples differently


def test_unanimous_outcomes_give_a_degenerate_interval() -> None:
    eps = [Ep(t, True, 2, 2, 1) for t in (1, 2) for _ in range(5)]
    m = macro_metrics(eps)
    assert (m.SR.value, m.SR.low, m.SR.high) == (100.0, 100.0, 100.0)


def test_tasks_are_grouped_by_family_when_they_have_one() -> None:
    # VirtualHome: one episode per task id, grouped by task type. Grouping by id
    # would give one-episode strata whose bootstrap interval collapses to a point.
    eps = [Ep(task=i, success=i % 2 == 0, goals_satisfied=i % 2, goals_total=1, n_replans=0,
              family="heat" if i < 6 else "fridge") for i in range(10)]
    per_task = task_metrics(eps)
    assert list(per_task) == ["fridge", "heat"]
    assert per_task["heat"].episodes == 6 and per_task["fridge"].episodes == 4
    overall = macro_metrics(eps)
    assert overall.SR.low is not None and overall.SR.high is not None
    assert overall.SR.low < overall.SR.high


def test_numeric_task_groups_sort_naturally() -> None:
    eps = [Ep(task=t, success=True, goals_satisfied=1, goals_total=1, n_replans=0) for t in (10, 2, 1)]
    assert list(task_metrics(eps)) == ["1", "2", "10"]
