"""An independent, deliberately plain recomputation of Table-I numbers from episodes.jsonl."""

from __future__ import annotations

import json
from collections import defaultdict
from pathlib import Path


def recompute(run_dir: Path) -> dict[tuple[str, str], dict[str, float | None]]:
    groups: dict[tuple[str, str], dict[str, list[dict]]] = defaultdict(lambda: defaultdict(list))
    for line in (run_dir / "episodes.jsonl").read_text().splitlines():
        if line.strip():
            ep = json.loads(line)
            groups[(ep["pipeline"], ep["model"])][ep.get("family") or str(ep["task"])].append(ep)
    out: dict[tuple[str, str], dict[str, float | None]] = {}
    for row, tasks in groups.items():
        srs, gcrs, sreps, attempts = [], [], [], []
        for eps in tasks.values():
            srs.append(100 * sum(1 for e in eps if e["success"]) / len(eps))
            gcrs.append(100 * sum(e["goals_satisfied"] / e["goals_total"] for e in eps) / len(eps))
            rep = [e for e in eps if len(e["replans"]) > 0]
            # calc_metrics: (successes - runs without replanning) / runs with replanning, else 0
            wins = sum(1 for e in eps if e["success"])
            sreps.append(100 * (wins - (len(eps) - len(rep))) / len(rep) if rep else 0.0)
            if rep:
                attempts.append(sum(100 * _resolved(e) / len(e["replans"]) for e in rep) / len(rep))
        replanned = any(e["replans"] for eps in tasks.values() for e in eps)
        out[row] = {
            "SR": sum(srs) / len(srs),
            "GCR": sum(gcrs) / len(gcrs),
            "SRep": sum(sreps) / len(sreps) if replanned else None,
            "SRep_attempts": sum(attempts) / len(attempts) if attempts else None,
            "episodes": sum(len(v) for v in tasks.values()),
        }
    return out


def _resolved(ep: dict) -> int:
    """Attempts whose plan ran to a successful end or was stopped only by a drop or a checker flip."""
    count = 0
    for rep in ep["replans"]:
        if rep["new_plan"] is None:
            continue
        last = [s for s in ep["steps"] if s["plan_index"] == rep["index"]][-1]
        if last["checker_success"]:
            count += ep["success"]
        else:
            reported = last.get("reported_success")
            reported = last["true_success"] if reported is None else reported
            count += bool(last.get("fault")) or last["checker_success"] != reported
    return count


def summary_numbers(run_dir: Path) -> dict[tuple[str, str], dict[str, float | None]]:
    summary = json.loads((run_dir / "summary.json").read_text())
    return {
        (row["pipeline"], row["model"]): {
            "SR": row["metrics"]["SR"]["value"],
            "GCR": row["metrics"]["GCR"]["value"],
            "SRep": row["metrics"]["SRep"]["value"],
            "SRep_attempts": row["metrics"]["SRep_attempts"]["value"],
            "episodes": row["episodes"],
        }
        for row in summary["rows"]
    }


def assert_close(a: dict, b: dict) -> None:
    assert a.keys() == b.keys()
    for key in a:
        for metric in ("SR", "GCR", "SRep", "SRep_attempts", "episodes"):
            x, y = a[key][metric], b[key][metric]
            assert (x is None) == (y is None), (key, metric, x, y)
            if x is not None:
                assert abs(x - y) < 1e-9, (key, metric, x, y)


WALL_FIELDS = {"wall_time_s", "latency_s", "elapsed_s", "recorded_latency_s", "episode_time_mean_s",
               "episode_time_p95_s"}


def strip_timing(value):  # type: ignore[no-untyped-def]
    """A JSON value without wall-time/latency fields (they differ between runs)."""
    if isinstance(value, dict):
        return {k: strip_timing(v) for k, v in value.items() if k not in WALL_FIELDS}
    if isinstance(value, list):
        return [strip_timing(v) for v in value]
    return value


def comparable_summary(run_dir: Path) -> dict:
    summary = json.loads((run_dir / "summary.json").read_text())
    summary.pop("run", None)
    return strip_timing(summary)


def comparable_episodes(run_dir: Path) -> list[dict]:
    eps = [json.loads(line) for line in (run_dir / "episodes.jsonl").read_text().splitlines() if line.strip()]
    eps.sort(key=lambda e: (e["pipeline"], e["model"], e["task"], e["run"]))
    return [strip_timing(e) for e in eps]
