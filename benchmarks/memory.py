"""Peak resident memory of a 100-scenario run (DESIGN §11: under 1 GiB).

Starts ``lera-flow run`` (tabletop, ``lera`` + ``reference``, 10 tasks x 10
runs, ``--jobs 2``) in a subprocess and samples the summed RSS of its whole
process tree (parent, forkserver, workers) from /proc every 0.1 s. Prints the
peak and its ratio to the 1 GiB goal. Linux only.

    python benchmarks/memory.py [--jobs 2] [--pipeline lera]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from process_tree import run_sampled  # noqa: E402

GOAL_BYTES = 1 << 30


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--pipeline", default="lera")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        command = [
            sys.executable, "-m", "lera_flow", "run", "--env", "tabletop", "--pipeline", args.pipeline,
            "--model", "reference", "--tasks", "all", "--runs", "10", "--jobs", str(args.jobs),
            "--out", str(Path(tmp) / "run"), "--cache-mode", "off", "--no-progress",
        ]
        code, elapsed, peak, pss, err = run_sampled(command)
    if code != 0:
        print(f"run failed with exit code {code}:\n{err}", file=sys.stderr)
        return 1
    print(
        f"{args.pipeline} + reference, 100 scenarios, --jobs {args.jobs}: peak resident memory of the "
        f"process tree {peak / 2**20:.0f} MiB RSS = {peak / GOAL_BYTES:.2f} x the 1 GiB goal "
        f"({'OK' if peak < GOAL_BYTES else 'over'}); proportional (shared pages split) {pss / 2**20:.0f} MiB; "
        f"{elapsed:.1f} s"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
