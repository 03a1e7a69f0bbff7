"""The paper's metrics (Sec. IV) over episode records, with bootstrap intervals.

SR: share of successful episodes. GCR: share of satisfied goal pairs per
episode, averaged. SRep comes two ways. ``SRep`` is what the official code
computes (AmpiroMax/LERa ``calc_metrics``), which gave Table I: per task,
(successes - episodes without a replan) / episodes with a replan, 0 for a task
in which nothing replanned, averaged over all tasks; ``SRep_replanned`` is the same
per task, averaged over the tasks that replanned only. ``SRep_attempts`` is the
paper's definition: per episode, the replanning attempts that resolved their
failure over all its attempts, averaged over the episodes that replanned.
All in percent, per task and macro-averaged over tasks; 95% intervals by a
seeded, task-stratified bootstrap. Either SRep is undefined when nothing replanned.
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
    def replans_resolved(self) -> int:
        """Replanning attempts that resolved their failure."""
        ...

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
    """As the official code computes it (Table I's column)."""
    SRep_attempts: Estimate = Estimate(value=None)
    """As the paper defines it: resolved attempts per attempt, averaged over episodes."""
    SRep_replanned: Estimate = Estimate(value=None)
    """The official per-task formula averaged over the tasks that replanned only: a task
    without a replan is n/a here, not the 0 the official code counts."""


def _gcr(e: Scored) -> float:
    return 100.0 * e.goals_satisfied / e.goals_total if e.goals_total else 0.0


def success_rate(episodes: Sequence[Scored]) -> float | None:
    return 100.0 * sum(e.success for e in episodes) / len(episodes) if episodes else None


def goal_condition_rate(episodes: Sequence[Scored]) -> float | None:
    return sum(_gcr(e) for e in episodes) / len(episodes) if episodes else None


def replanning_success_rate(episodes: Sequence[Scored]) -> float | None:
    """The official per-task SRep: (successes - episodes without a replan) / episodes with one.

    It equals the share of replanned episodes that succeeded when every episode without
    a replan succeeded (as with a perfect checker); None when nothing replanned.
    """
    replanned = sum(1 for e in episodes if e.n_replans >= 1)
    if not replanned:
        return None
    return 100.0 * (sum(e.success for e in episodes) - (len(episodes) - replanned)) / replanned


def _attempt_share(e: Scored) -> float:
    return 100.0 * e.replans_resolved / e.n_replans


def attempt_success_rate(episodes: Sequence[Scored]) -> float | None:
    """The paper's SRep: resolved attempts / attempts per episode, averaged over episodes that replanned."""
    replanned = [e for e in episodes if e.n_replans >= 1]
    return sum(_attempt_share(e) for e in replanned) / len(replanned) if replanned else None


def _natural(group: str) -> tuple[int, int | str]:
    return (0, int(group)) if group.isdigit() else (1, group)


def by_task(episodes: Iterable[Scored]) -> dict[str, list[Scored]]:
    """Episodes per task group, groups in natural order ("2" before "10")."""
    groups: dict[str, list[Scored]] = defaultdict(list)
    for e in episodes:
        groups[e.group].append(e)
    return dict(sorted(groups.items(), key=lambda item: _natural(item[0])))


class _Columns:
    """Per-task columns: success (0/1), GCR (percent), replanned (0/1), attempt share (percent)."""

    def __init__(self, episodes: Sequence[Scored]) -> None:
        self.success = np.array([float(e.success) for e in episodes])
        self.gcr = np.array([_gcr(e) for e in episodes])
        self.replanned = np.array([float(e.n_replans >= 1) for e in episodes])
        self.attempts = np.array([_attempt_share(e) if e.n_replans >= 1 else 0.0 for e in episodes])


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
    """SR, GCR and both SReps macro-averaged over tasks, with task-stratified bootstrap intervals."""
    groups = by_task(episodes)
    none = Estimate(value=None)
    if not groups:
        return MetricSet(episodes=0, replanned=0, SR=none, GCR=none, SRep=none, SRep_attempts=none)
    replanned = sum(1 for e in episodes if e.n_replans >= 1)
    sr = _mean_defined([success_rate(g) for g in groups.values()])
    gc = _mean_defined([goal_condition_rate(g) for g in groups.values()])
    # official: a task in which nothing replanned counts as 0
    srep = sum(replanning_success_rate(g) or 0.0 for g in groups.values()) / len(groups) if replanned else None
    srep_replanned = _mean_defined([replanning_success_rate(g) for g in groups.values()])
    attempts = _mean_defined([attempt_success_rate(g) for g in groups.values()])
    rng = np.random.default_rng(seed)
    boot_sr = np.zeros(resamples)
    boot_gc = np.zeros(resamples)
    boot_srep = np.zeros(resamples)
    boot_att_sum = np.zeros(resamples)
    boot_att_cnt = np.zeros(resamples)
    for group in groups.values():  # tasks may have different episode counts
        cols = _Columns(group)
        idx = rng.integers(0, len(group), size=(resamples, len(group)))
        s, g, r, a = cols.success[idx], cols.gcr[idx], cols.replanned[idx], cols.attempts[idx]
        boot_sr += 100.0 * s.mean(axis=1)
        boot_gc += g.mean(axis=1)
        n_rep = r.sum(axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            boot_srep += np.where(n_rep > 0, 100.0 * (s.sum(axis=1) - (len(group) - n_rep)) / n_rep, 0.0)
            boot_att_sum += np.where(n_rep > 0, a.sum(axis=1) / n_rep, 0.0)
        boot_att_cnt += n_rep > 0
    n_tasks = len(groups)
    with np.errstate(invalid="ignore", divide="ignore"):
        boot_att = np.where(boot_att_cnt > 0, boot_att_sum / boot_att_cnt, np.nan)
        boot_srep_defined = np.where(boot_att_cnt > 0, boot_srep / boot_att_cnt, np.nan)
    return MetricSet(
        episodes=len(episodes),
        replanned=replanned,
        SR=_estimate(sr, boot_sr / n_tasks),
        GCR=_estimate(gc, boot_gc / n_tasks),
        SRep=_estimate(srep, boot_srep / n_tasks),
        SRep_attempts=_estimate(attempts, boot_att),
        SRep_replanned=_estimate(srep_replanned, boot_srep_defined),
    )


def _estimate(value: float | None, samples: np.ndarray) -> Estimate:
    if value is None:
        return Estimate(value=None)
    low, high = _interval(samples)
    return Estimate(value=value, low=low, high=high)


def task_metrics(
    episodes: Sequence[Scored], *, resamples: int = 2000, seed: int = 0
) -> dict[str, MetricSet]:
    """The same metrics for each task group on its own."""
    return {
        task: macro_metrics(group, resamples=resamples, seed=seed + index)
        for index, (task, group) in enumerate(by_task(episodes).items(), start=1)
    }
