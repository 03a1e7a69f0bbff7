"""The paper's metrics (Sec. IV) over episode records, with bootstrap intervals.

SR: share of successful episodes. GCR: share of satisfied goal pairs per
episode, averaged. SRep: among episodes that replanned at least once, the share
that succeeded (undefined when none replanned). All in percent, per task and
macro-averaged over tasks; 95% intervals by a seeded, task-stratified bootstrap.
"""

from __future__ import annotations

from collections import defaultdict
from typing import Iterable, Protocol, Sequence

import numpy as np
from pydantic import BaseModel, ConfigDict


class Scored(Protocol):
    """What the metrics read from an episode (``EpisodeRecord`` has all of it)."""

    task: int
    success: bool
    goals_satisfied: int
    goals_total: int

    @property
    def n_replans(self) -> int: ...

    @property
    def group(self) -> str:
        """The task group (tabletop: the task number; VirtualHome: the task type)."""
        ...


class Estimate(BaseModel):
    """A metric in percent with its 95% interval; ``value`` None means undefined."""

    model_config = ConfigDict(frozen=True)

    value: float | None
    low: float | None = None
    high: float | None = None

    def overlaps(self, other: "Estimate") -> bool | None:
        if None in (self.low, self.high, other.low, other.high):
            return None
        return bool(self.low <= other.high and other.low <= self.high)  # type: ignore[operator]


class MetricSet(BaseModel):
    model_config = ConfigDict(frozen=True)

    episodes: int
    replanned: int
    """Episodes with at least one replan (SRep's denominator)."""
    SR: Estimate
    GCR: Estimate
    SRep: Estimate


def _gcr(e: Scored) -> float:
    return 100.0 * e.goals_satisfied / e.goals_total if e.goals_total else 0.0


def success_rate(episodes: Sequence[Scored]) -> float | None:
    return 100.0 * sum(e.success for e in episodes) / len(episodes) if episodes else None


def goal_condition_rate(episodes: Sequence[Scored]) -> float | None:
    return sum(_gcr(e) for e in episodes) / len(episodes) if episodes else None


def replanning_success_rate(episodes: Sequence[Scored]) -> float | None:
    replanned = [e for e in episodes if e.n_replans >= 1]
    return 100.0 * sum(e.success for e in replanned) / len(replanned) if replanned else None


def _natural(group: str) -> tuple[int, int | str]:
    return (0, int(group)) if group.isdigit() else (1, group)


def by_task(episodes: Iterable[Scored]) -> dict[str, list[Scored]]:
    """Episodes per task group, groups in natural order ("2" before "10")."""
    groups: dict[str, list[Scored]] = defaultdict(list)
    for e in episodes:
        groups[e.group].append(e)
    return dict(sorted(groups.items(), key=lambda item: _natural(item[0])))


class _Columns:
    """Per-task columns: success (0/1), GCR (percent), replanned (0/1)."""

    def __init__(self, episodes: Sequence[Scored]) -> None:
        self.success = np.array([float(e.success) for e in episodes])
        self.gcr = np.array([_gcr(e) for e in episodes])
        self.replanned = np.array([float(e.n_replans >= 1) for e in episodes])


def _interval(samples: np.ndarray) -> tuple[float | None, float | None]:
    samples = samples[~np.isnan(samples)]
    if samples.size == 0:
        return None, None
    low, high = np.percentile(samples, [2.5, 97.5])
    return float(low), float(high)


def _mean_defined(values: list[float | None]) -> float | None:
    defined = [v for v in values if v is not None]
    return sum(defined) / len(defined) if defined else None


def macro_metrics(
    episodes: Sequence[Scored], *, resamples: int = 2000, seed: int = 0
) -> MetricSet:
    """SR, GCR, SRep macro-averaged over tasks, with task-stratified bootstrap intervals."""
    groups = by_task(episodes)
    if not groups:
        none = Estimate(value=None)
        return MetricSet(episodes=0, replanned=0, SR=none, GCR=none, SRep=none)
    sr = _mean_defined([success_rate(g) for g in groups.values()])
    gc = _mean_defined([goal_condition_rate(g) for g in groups.values()])
    srep = _mean_defined([replanning_success_rate(g) for g in groups.values()])
    rng = np.random.default_rng(seed)
    boot_sr = np.zeros(resamples)
    boot_gc = np.zeros(resamples)
    boot_rep_num = np.zeros(resamples)
    boot_rep_cnt = np.zeros(resamples)
    for group in groups.values():  # tasks may have different episode counts
        cols = _Columns(group)
        idx = rng.integers(0, len(group), size=(resamples, len(group)))
        s, g, r = cols.success[idx], cols.gcr[idx], cols.replanned[idx]
        boot_sr += 100.0 * s.mean(axis=1)
        boot_gc += g.mean(axis=1)
        n_rep = r.sum(axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            task_srep = np.where(n_rep > 0, 100.0 * (s * r).sum(axis=1) / n_rep, 0.0)
        boot_rep_num += task_srep
        boot_rep_cnt += n_rep > 0
    n_tasks = len(groups)
    with np.errstate(invalid="ignore", divide="ignore"):
        boot_srep = np.where(boot_rep_cnt > 0, boot_rep_num / boot_rep_cnt, np.nan)
    replanned = sum(1 for e in episodes if e.n_replans >= 1)
    return MetricSet(
        episodes=len(episodes),
        replanned=replanned,
        SR=Estimate(value=sr, **dict(zip(("low", "high"), _interval(boot_sr / n_tasks)))),
        GCR=Estimate(value=gc, **dict(zip(("low", "high"), _interval(boot_gc / n_tasks)))),
        SRep=Estimate(value=srep, **dict(zip(("low", "high"), _interval(boot_srep))))
        if srep is not None
        else Estimate(value=None),
    )


def task_metrics(
    episodes: Sequence[Scored], *, resamples: int = 2000, seed: int = 0
) -> dict[str, MetricSet]:
    """The same metrics for each task group on its own."""
    return {
        task: macro_metrics(group, resamples=resamples, seed=seed + index)
        for index, (task, group) in enumerate(by_task(episodes).items(), start=1)
    }
