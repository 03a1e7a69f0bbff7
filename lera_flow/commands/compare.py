"""``lera-flow compare runs/A runs/B ...``: Table-I rows of several runs side by side.

Rows line up by pipeline across runs whatever their model (``compare
runs/gpt4o runs/gemini``). Each shows SR/GCR/SRep per run, the difference to
the first run that has the row, whether the 95% intervals overlap and, for SR,
an exact McNemar test against the first run when both ran the same episodes. Before
that it checks that the runs are comparable (environment and its options,
tasks, runs per task, episode counts): each mismatch is a warning, and runs of
different environments are refused without ``--force``. Reads each run's
``summary.json`` and ``run.json``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from lera_flow.errors import UsageError


def load_summaries(dirs: list[str]):  # type: ignore[no-untyped-def]
    from lera_flow.evaluation.summary import RunSummary

    out = []
    for d in dirs:
        path = Path(d) / "summary.json"
        if not path.is_file():
            raise UsageError(f"{d}: no summary.json (is it a finished lera-flow run directory?)")
        try:
            out.append((d, RunSummary.model_validate_json(path.read_text(encoding="utf-8"))))
        except ValueError as exc:
            raise UsageError(f"{path}: not a lera-flow summary ({exc})") from None
    return out


def load_experiments(dirs: list[str]) -> list[dict[str, Any]]:
    """Each run's ``run.json`` experiment ({} when a run has none to read)."""
    from lera_flow.evaluation.config import load_run_config

    return [config.experiment() if (config := load_run_config(d)) else {} for d in dirs]


def mismatches(dirs: list[str], experiments: list[dict[str, Any]], named: list[Any]) -> tuple[list[str], bool]:
    """Warnings for everything that differs from the first run, and whether the environments differ."""
    warnings: list[str] = []
    first_dir, first = dirs[0], experiments[0]
    env_differs = False
    for d, exp, (_, summary) in zip(dirs[1:], experiments[1:], named[1:]):
        for field, label in (("env", "environment"), ("env_options", "environment options"),
                             ("tasks", "tasks"), ("runs", "runs per task"),
                             ("agent", "agent options")):
            if exp.get(field) != first.get(field):
                warnings.append(f"{label} differ: {first_dir} has {_short(first.get(field))}, "
                                f"{d} has {_short(exp.get(field))}")
                env_differs = env_differs or field == "env"
    counts = [s.episodes for _, s in named]
    if len(set(counts)) > 1:
        warnings.append("episode counts differ: " + ", ".join(f"{d} {n}" for d, n in zip(dirs, counts)))
    incomplete = [d for d, (_, s) in zip(dirs, named) if s.episodes < s.expected_episodes]
    if incomplete:
        warnings.append(f"incomplete runs (resume them for a fair comparison): {', '.join(incomplete)}")
    return warnings, env_differs


def _short(value: Any) -> str:
    text = json.dumps(value, sort_keys=True)
    return text if len(text) <= 80 else text[:77] + "..."


def row_keys(named) -> list[tuple[str, str | None]]:  # type: ignore[no-untyped-def]
    """The rows to line up: by pipeline across runs whatever the model; a pipeline that one
    run holds with several models is lined up by (pipeline, model)."""
    several = {r.pipeline for _, s in named for r in s.rows
               if sum(x.pipeline == r.pipeline for x in s.rows) > 1}
    keys: list[tuple[str, str | None]] = []
    for _, summary in named:
        for row in summary.rows:
            key = (row.pipeline, row.model if row.pipeline in several else None)
            if key not in keys:
                keys.append(key)
    return keys


def _outcomes(run_dir: str, pipeline: str, model: str) -> dict[tuple[int, int], bool]:
    """(task, run) -> success of the row's finished episodes (those Table I counts)."""
    from lera_flow.agent.records import NOT_TASK_RESULTS
    from lera_flow.evaluation.episode_log import EpisodeStore

    return {(r.task, r.run): r.success for r in EpisodeStore(run_dir).load()
            if r.pipeline == pipeline and r.model == model and r.failure not in NOT_TASK_RESULTS}


def compare_rows(named, names: dict[str, str] | None = None) -> list[dict[str, Any]]:  # type: ignore[no-untyped-def]
    """One row per (pipeline, metric): each run's estimate, deltas to the first, overlaps, and
    for SR a paired test against the first run when both hold the same episodes."""
    from lera_flow.evaluation.paired import paired_sr

    out = []
    for pipeline, model in row_keys(named):
        found = [next((r for r in s.rows if r.pipeline == pipeline and model in (None, r.model)), None)
                 for _, s in named]
        first = next(r for r in found if r is not None)
        first_dir = next(d for (d, _), r in zip(named, found) if r is first)
        labels = list(dict.fromkeys(r.model_label for r in found if r is not None))
        paired = [paired_sr(_outcomes(first_dir, first.pipeline, first.model), _outcomes(d, r.pipeline, r.model))
                  for (d, _), r in zip(named, found) if r is not None and r is not first]
        for metric in ("SR", "GCR", "SRep", "SRep_attempts"):
            base = getattr(first.metrics, metric)
            values, deltas, overlaps = [], [], []
            for r in found:
                est = getattr(r.metrics, metric) if r is not None else None
                values.append(est)
                if r is not None and r is not first and est.value is not None and base.value is not None:
                    deltas.append(round(est.value - base.value, 2))
                    overlaps.append(est.overlaps(base))
            out.append({"agent": (names or {}).get(pipeline, first.agent_label), "model": " vs ".join(labels),
                        "metric": metric, "estimates": values, "deltas": deltas, "overlaps": overlaps,
                        "paired": paired if metric == "SR" else []})
    return out


def _paired_cell(tests: list[Any]) -> str:
    if not tests:
        return "-"
    return ", ".join("n/a (other episodes)" if t is None else
                     f"p={t.p_value:.3g} (first only {t.only_a}, other only {t.only_b}, n={t.episodes})"
                     for t in tests)


def compare_table(named, names: dict[str, str] | None = None) -> str:  # type: ignore[no-untyped-def]
    from lera_flow.evaluation.writers import fmt_estimate

    head = "| Agent | Model | Metric | " + " | ".join(Path(d).name or d for d, _ in named)
    head += " | Δ vs first | 95% intervals overlap | paired SR test (exact McNemar) |"
    lines = [head, "|---|---|---|" + "---:|" * len(named) + "---:|---|---|"]
    for row in compare_rows(named, names):
        cells = [fmt_estimate(e) if e is not None else "-" for e in row["estimates"]]
        deltas = ", ".join(f"{d:+.2f}" for d in row["deltas"]) or "-"
        overlaps = ", ".join("?" if o is None else ("yes" if o else "NO") for o in row["overlaps"]) or "-"
        lines.append(f"| {row['agent']} | {row['model']} | {row['metric']} | " + " | ".join(cells)
                     + f" | {deltas} | {overlaps} | {_paired_cell(row['paired'])} |")
    return "\n".join(lines)


def main(args: argparse.Namespace) -> int:
    dirs = list(args.runs)
    if len(dirs) < 2:
        raise UsageError("compare needs at least two run directories")
    named = load_summaries(dirs)
    experiments = load_experiments(dirs)
    warnings, env_differs = mismatches(dirs, experiments, named)
    if env_differs and not args.force:
        envs = ", ".join(f"{d}: {e.get('env', '?')}" for d, e in zip(dirs, experiments))
        raise UsageError(f"the runs are of different environments ({envs}); their numbers do not compare. "
                         "Add --force to compare them anyway")
    from lera_flow.evaluation.summary import pipeline_names

    names: dict[str, str] = {}
    for experiment in experiments:
        names.update(pipeline_names(experiment.get("resolved_pipelines", {})))
    if args.json:
        rows = [{**r, "estimates": [e.model_dump(mode="json") if e is not None else None for e in r["estimates"]],
                 "paired": [t.model_dump(mode="json") if t is not None else None for t in r["paired"]]}
                for r in compare_rows(named, names)]
        print(json.dumps({"runs": dirs, "warnings": warnings, "rows": rows}, indent=2))
        return 0
    table = compare_table(named, names)
    for warning in warnings:
        print(f"lera-flow compare: warning: {warning}", file=sys.stderr)
    print(table)
    return 0
