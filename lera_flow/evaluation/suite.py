"""Scenarios of a run: the cross product pipelines x models x tasks x runs.

Parses ``--tasks all|1,3,5`` against an environment's task ids and lists the
episode keys in one canonical order (the order summaries and reports use,
whatever order the pool finishes them in).
"""

from __future__ import annotations

from typing import Sequence

from lera_flow.agent.episode import ORACLE_PIPELINE
from lera_flow.agent.records import EpisodeKey
from lera_flow.errors import UsageError

MAX_EPISODES = 100_000
"""Largest run: its keys, records and summaries are held in memory. Bigger sweeps
are several runs (``--tasks``/``--runs`` slices, or one ``--out`` per model)."""


def parse_tasks(spec: str, available: Sequence[int]) -> list[int]:
    """``all`` or a comma-separated list of task ids (ranges like ``2-4`` too)."""
    if spec.strip().lower() == "all":
        return sorted(available)
    chosen: list[int] = []
    for part in spec.split(","):
        part = part.strip()
        if not part:
            continue
        try:
            if "-" in part:
                lo, hi = (int(x) for x in part.split("-", 1))
                ids = [t for t in available if lo <= t <= hi]
                if not ids:
                    raise UsageError(f"--tasks: no task in {part} (tasks: {_span(available)})")
            else:
                ids = [int(part)]
        except ValueError:
            raise UsageError(f"--tasks: {part!r} is not a task id (use 'all' or e.g. 1,3,5)") from None
        for task in ids:
            if task not in available:
                raise UsageError(f"--tasks: no task {task} (tasks: {_span(available)})")
            if task not in chosen:
                chosen.append(task)
    if not chosen:
        raise UsageError("--tasks: no task given")
    return sorted(chosen)


def scenario_keys(
    pipelines: Sequence[str], models: Sequence[str], tasks: Sequence[int], runs: int
) -> list[EpisodeKey]:
    """Every (pipeline, model, task, run). The Oracle (``none``) calls no model, so it
    runs once, under the first model, however many models are given."""
    if runs < 1:
        raise UsageError(f"--runs must be at least 1 (got {runs})")
    per_model = sum(1 if p == ORACLE_PIPELINE else len(models) for p in pipelines)
    total = per_model * len(tasks) * runs
    if total > MAX_EPISODES:
        raise UsageError(
            f"this run would have {total:,} episodes ({len(tasks)} task(s) x {runs:,} run(s) x "
            f"{per_model} pipeline/model pair(s)); the limit is {MAX_EPISODES:,} per run directory: "
            "split it with --tasks or fewer --runs"
        )
    return [
        (p, m, t, r)
        for p in pipelines
        for m in (models[:1] if p == ORACLE_PIPELINE else models)
        for t in tasks
        for r in range(runs)
    ]


def _span(available: Sequence[int]) -> str:
    ids = sorted(available)
    if len(ids) > 12 and ids == list(range(ids[0], ids[-1] + 1)):
        return f"{ids[0]}..{ids[-1]}"
    shown = ", ".join(map(str, ids[:12]))
    return shown + (f", ... ({len(ids)} in all)" if len(ids) > 12 else "")


def sort_key(key: EpisodeKey, pipelines: Sequence[str], models: Sequence[str]) -> tuple[int, int, int, int]:
    """Canonical order: as the pipelines and models were given, then task, then run."""
    p, m, t, r = key
    return (pipelines.index(p) if p in pipelines else len(pipelines),
            models.index(m) if m in models else len(models), t, r)
