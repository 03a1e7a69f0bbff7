"""The Ray executor against the local one: the same 200-episode reference sweep, timed side by side.

Runs ``lera-flow run --env tabletop --pipeline none lera --model reference
--tasks all --runs 10 --jobs 2`` with ``--executor local`` and with
``--executor ray`` (a local Ray instance started by the run), end to end, and
prints both wall times and their ratio (goal: Ray within 1.5x of local), and
whether the two runs' records are the same.

    python benchmarks/ray_executor.py [--repeats 1]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

GOAL = 1.5


def run(executor: str, out: Path) -> float:
    command = [sys.executable, "-m", "lera_flow", "run", "--env", "tabletop", "--pipeline", "none", "lera",
               "--model", "reference", "--tasks", "all", "--runs", "10", "--jobs", "2", "--executor", executor,
               "--cache-mode", "off", "--no-progress", "--out", str(out)]
    started = time.perf_counter()
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - started


def records(out: Path) -> list[dict]:
    drop = {"wall_time_s", "latency_s"}

    def clean(value):  # type: ignore[no-untyped-def]
        if isinstance(value, dict):
            return {k: clean(v) for k, v in value.items() if k not in drop}
        if isinstance(value, list):
            return [clean(v) for v in value]
        return value

    rows = [clean(json.loads(line)) for line in (out / "episodes.jsonl").read_text().splitlines()]
    return sorted(rows, key=lambda r: (r["pipeline"], r["task"], r["run"]))


def main() -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--repeats", type=int, default=1, help="runs of each executor (the median is kept)")
    args = parser.parse_args()
    times: dict[str, list[float]] = {"local": [], "ray": []}
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.repeats):
            for executor in ("local", "ray"):  # paired, alternating
                times[executor].append(run(executor, Path(tmp) / f"{executor}-{i}"))
        same = records(Path(tmp) / "local-0") == records(Path(tmp) / "ray-0")
    local = sorted(times["local"])[len(times["local"]) // 2]
    ray = sorted(times["ray"])[len(times["ray"]) // 2]
    print(f"200 episodes (Oracle + lera/reference, --jobs 2): local {local:.1f} s, ray {ray:.1f} s, "
          f"ray/local {ray / local:.2f}x (goal at most {GOAL:.1f}x: {'met' if ray / local <= GOAL else 'missed'}); "
          f"records identical: {same}")
    return 0 if same else 1


if __name__ == "__main__":
    raise SystemExit(main())
