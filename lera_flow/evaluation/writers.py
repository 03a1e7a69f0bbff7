"""Writes a ``RunSummary`` as summary.md (Table-I layout), summary.csv and summary.json.

The Markdown table is also what ``lera-flow run`` prints at the end. Unknown
token counts and costs are written as ``unknown``, never as 0.
"""

from __future__ import annotations

import csv
import io
import os
from pathlib import Path

from lera_flow.atomic_files import write_atomic
from lera_flow.evaluation.causes import no_answer_sentence
from lera_flow.evaluation.metrics import Estimate, MetricSet
from lera_flow.evaluation.summary import RowSummary, RunSummary, Usage

SUMMARY_FILES = ("summary.md", "summary.csv", "summary.json")


def fmt_value(value: float | None) -> str:
    return "-" if value is None else f"{value:.2f}"


def fmt_estimate(est: Estimate) -> str:
    if est.value is None:
        return "-"
    if est.low is None or est.high is None:
        return f"{est.value:.2f}"
    return f"{est.value:.2f} [{est.low:.1f}, {est.high:.1f}]"


def fmt_tokens(usage: Usage) -> str:
    if usage.prompt_tokens is None and usage.completion_tokens is None:
        return "unknown" if usage.model_calls else "0"
    total = (usage.prompt_tokens or 0) + (usage.completion_tokens or 0)
    extra = f" (+{usage.tokens_unknown_calls} calls unknown)" if usage.tokens_unknown_calls else ""
    return f"{total}{extra}"


def fmt_cost(usage: Usage) -> str:
    if usage.cost_usd is None:
        return "unknown" if usage.model_calls else "$0"
    extra = f" (+{usage.cost_unknown_calls} calls unknown)" if usage.cost_unknown_calls else ""
    return f"${usage.cost_usd:.4f}{extra}"


def fmt_rate(value: float | None) -> str:
    return "-" if value is None else f"{value:.0f}%"


def table_one(summary: RunSummary, *, cost: bool = False) -> str:
    """The paper's Table-I layout: one row per (pipeline, model), macro over tasks, 95% CI;
    ``cost`` adds each row's cost (the terminal's table)."""
    lines = [
        "| Agent | Model | Episodes | SR ↑ | GCR ↑ | SRep ↑ | SRep (code) ↑ | SRep (paper) ↑ |" + (" Cost |" if cost else ""),
        "|---|---|---:|---:|---:|---:|---:|---:|" + ("---:|" if cost else ""),
    ]
    for row in summary.rows:
        m = row.metrics
        lines.append(
            f"| {row.agent_label} | {row.model_label} | {row.episodes} | {fmt_estimate(m.SR)} "
            f"| {fmt_estimate(m.GCR)} | {fmt_estimate(m.SRep_replanned)} | {fmt_estimate(m.SRep)} "
            f"| {fmt_estimate(m.SRep_attempts)} |"
            + (f" {fmt_cost(row.usage)} |" if cost else "")
        )
    return "\n".join(lines)


SREP_LINE = (
    "SRep: tasks (VirtualHome: categories) without a replan are n/a and left out of the average; "
    "SRep (code) is the official figure, which counts them as 0."
)
"""The line under the table: why SRep and SRep (code) differ."""


SREP_NOTE = (
    "SRep (code) is SRep as the official LERa code computes it (Table I): per task, (successes - "
    "episodes without a replan) / episodes with a replan, 0 for a task without one, averaged over "
    "tasks. SRep (paper) follows the paper's definition: per episode, the replanning attempts that "
    "resolved their failure / all its attempts, averaged over the episodes that replanned."
)


def _usage_table(summary: RunSummary) -> str:
    lines = [
        "| Agent | Model | Replans | Model calls | Tokens | Cost | Cache hits | Failures "
        "| Episode time, mean / p95 (s) |",
        "|---|---|---:|---:|---:|---:|---:|---|---:|",
    ]
    for row in summary.rows:
        u = row.usage
        failures = ", ".join(f"{k}: {v}" for k, v in row.failures.items()) or "-"
        lines.append(
            f"| {row.agent_label} | {row.model_label} | {u.replans} | {u.model_calls} | "
            f"{fmt_tokens(u)} | {fmt_cost(u)} | {fmt_rate(u.cache_hit_rate)} | {failures} | "
            f"{_seconds(u.episode_time_mean_s)} / {_seconds(u.episode_time_p95_s)} |"
        )
    return "\n".join(lines)


def _seconds(value: float | None) -> str:
    return "-" if value is None else f"{value:.2f}"


def _task_table(row: RowSummary) -> str:
    lines = ["| Task | Episodes | SR | GCR | SRep | SRep (code) | SRep (paper) |", "|---:|---:|---:|---:|---:|---:|---:|"]
    for t in row.tasks:
        m = t.metrics
        srep = "n/a" if m.SRep_replanned.value is None else fmt_value(m.SRep_replanned.value)
        lines.append(
            f"| {t.task} | {m.episodes} | {fmt_value(m.SR.value)} | {fmt_value(m.GCR.value)} "
            f"| {srep} | {fmt_value(m.SRep.value)} | {fmt_value(m.SRep_attempts.value)} |"
        )
    return "\n".join(lines)


def missing_text(summary: RunSummary) -> str:
    """How many episodes Table I lacks and why, e.g. ``4 missing (4 provider_error); resume with
    --resume``."""
    absent = summary.expected_episodes - summary.episodes
    why = ", ".join(f"{n} {cause}" for cause, n in summary.missing.items())
    if absent > sum(summary.missing.values()):
        why = ", ".join(filter(None, (why, f"{absent - sum(summary.missing.values())} not run")))
    return f"{absent} missing ({why}); resume with --resume"


def render_markdown(summary: RunSummary) -> str:
    state = "complete" if summary.complete else f"INCOMPLETE: {missing_text(summary)}"
    parts = [
        f"# lera-flow run {summary.run}".rstrip(),
        "",
        f"{summary.episodes}/{summary.expected_episodes} episodes, {state}. "
        "SR, GCR, SRep in percent, macro-averaged over tasks; "
        f"[95% bootstrap interval, {summary.bootstrap['resamples']} task-stratified resamples].",
        "",
        table_one(summary),
        "",
        SREP_LINE,
        "",
        SREP_NOTE,
        "",
        "## Usage",
        "",
        _usage_table(summary),
        "",
        summary.calls_line + ".",
    ]
    said = [f"- {row.agent_label} / {row.model_label}: {no_answer_sentence(row.no_answers)}"
            for row in summary.rows if row.no_answers]
    if said:
        parts += ["", "Replans without an answer (the replan ends there, at whichever stage):", "", *said]
    if any(row.usage.votes for row in summary.rows):
        parts += ["", "## Votes", "", vote_table(summary)]
    for row in summary.rows:
        parts += ["", f"## Per task: {row.agent_label} / {row.model_label}", "", _task_table(row)]
    return "\n".join(parts) + "\n"


def vote_table(summary: RunSummary) -> str:
    """Rows whose pipeline votes (``samples: N``): answers per vote, and how often the
    vote chose another plan than the first answer."""
    lines = ["| Agent | Model | Votes | Samples per vote | Overruled the first answer |",
             "|---|---|---:|---:|---:|"]
    for row in summary.rows:
        u = row.usage
        if u.votes:
            lines.append(f"| {row.agent_label} | {row.model_label} | {u.votes} | {u.samples_per_vote:.1f} | "
                         f"{u.vote_overruled} ({100.0 * u.vote_overruled / u.votes:.0f}%) |")
    return "\n".join(lines)


CSV_FIELDS = (
    "pipeline", "model", "task", "episodes", "replanned",
    "SR", "SR_low", "SR_high", "GCR", "GCR_low", "GCR_high", "SRep", "SRep_low", "SRep_high",
    "SRep_attempts", "SRep_attempts_low", "SRep_attempts_high", "replans", "model_calls", "cache_hits", "prompt_tokens", "completion_tokens", "cost_usd",
    "cost_unknown_calls", "wall_time_s", "SRep_replanned", "SRep_replanned_low", "SRep_replanned_high",
)


def _metric_cells(m: MetricSet) -> dict[str, object]:
    cells: dict[str, object] = {"episodes": m.episodes, "replanned": m.replanned}
    for name in ("SR", "GCR", "SRep", "SRep_attempts", "SRep_replanned"):
        est: Estimate = getattr(m, name)
        cells[name], cells[f"{name}_low"], cells[f"{name}_high"] = est.value, est.low, est.high
    return cells


def render_csv(summary: RunSummary) -> str:
    """One line per (pipeline, model) with task ``macro``, then one per task."""
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=CSV_FIELDS, lineterminator="\n")
    writer.writeheader()
    for row in summary.rows:
        u = row.usage
        usage = {
            "replans": u.replans, "model_calls": u.model_calls, "cache_hits": u.cache_hits,
            "prompt_tokens": "unknown" if u.prompt_tokens is None and u.model_calls else u.prompt_tokens,
            "completion_tokens": "unknown" if u.completion_tokens is None and u.model_calls else u.completion_tokens,
            "cost_usd": "unknown" if u.cost_usd is None and u.model_calls else u.cost_usd,
            "cost_unknown_calls": u.cost_unknown_calls, "wall_time_s": round(u.wall_time_s, 3),
        }
        writer.writerow({"pipeline": row.pipeline, "model": row.model, "task": "macro",
                         **_metric_cells(row.metrics), **usage})
        for t in row.tasks:
            writer.writerow({"pipeline": row.pipeline, "model": row.model, "task": t.task,
                             **_metric_cells(t.metrics)})
    return buf.getvalue()


def write_summaries(run_dir: str | os.PathLike[str], summary: RunSummary) -> None:
    root = Path(run_dir)
    write_atomic(root / "summary.md", render_markdown(summary))
    write_atomic(root / "summary.csv", render_csv(summary))
    write_atomic(root / "summary.json", summary.model_dump_json(indent=2) + "\n")
