"""``lera-flow compare runs/A runs/B ...``: Table-I rows of several runs side by side.

For each (pipeline, model) row it shows SR/GCR/SRep per run, the difference to
the first run that has the row, and whether the 95% intervals overlap.
Reads only each run's ``summary.json``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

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


def compare_table(named) -> str:  # type: ignore[no-untyped-def]
    from lera_flow.evaluation.writers import fmt_estimate

    rows: list[tuple[str, str]] = []
    for _, summary in named:
        for row in summary.rows:
            if (row.pipeline, row.model) not in rows:
                rows.append((row.pipeline, row.model))
    head = "| Agent | Model | Metric | " + " | ".join(Path(d).name or d for d, _ in named)
    head += " | Δ vs first | 95% intervals overlap |"
    lines = [head, "|---|---|---|" + "---:|" * len(named) + "---:|---|"]
    for pipeline, model in rows:
        found = [
            next((r for r in s.rows if r.pipeline == pipeline and r.model == model), None)
            for _, s in named
        ]
        first = next(r for r in found if r is not None)
        for metric in ("SR", "GCR", "SRep", "SRep_attempts"):
            cells, deltas, overlaps = [], [], []
            base = getattr(first.metrics, metric)
            for r in found:
                if r is None:
                    cells.append("-")
                    continue
                est = getattr(r.metrics, metric)
                cells.append(fmt_estimate(est))
                if r is not first and est.value is not None and base.value is not None:
                    deltas.append(f"{est.value - base.value:+.2f}")
                    ov = est.overlaps(base)
                    overlaps.append("?" if ov is None else ("yes" if ov else "NO"))
            lines.append(
                f"| {first.agent_label} | {first.model_label} | {metric} | " + " | ".join(cells)
                + f" | {', '.join(deltas) or '-'} | {', '.join(overlaps) or '-'} |"
            )
    return "\n".join(lines)


def main(args: argparse.Namespace) -> int:
    if len(args.runs) < 2:
        raise UsageError("compare needs at least two run directories")
    print(compare_table(load_summaries(list(args.runs))))
    return 0
