"""Peak resident memory of a 100-scenario run (DESIGN §11: under 1 GiB).

Starts ``lera-flow run`` (tabletop, ``lera`` + ``reference``, 10 tasks x 10
runs, ``--jobs 2``) in a subprocess and samples the summed RSS of its whole
process tree (parent, forkserver, workers) from /proc every 0.1 s. Prints the
peak and its ratio to the 1 GiB goal. Linux only.

    python benchmarks/memory.py [--jobs 2] [--pipeline lera]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

GOAL_BYTES = 1 << 30


def _children() -> dict[int, list[int]]:
    tree: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        ppid = int(stat.rsplit(")", 1)[1].split()[1])
        tree.setdefault(ppid, []).append(int(entry.name))
    return tree


def tree_rss(root: int) -> int:
    """Summed resident bytes of ``root`` and all its descendants."""
    tree, total, todo = _children(), 0, [root]
    page = os.sysconf("SC_PAGE_SIZE")
    while todo:
        pid = todo.pop()
        try:
            total += int(Path(f"/proc/{pid}/statm").read_text().split()[1]) * page
        except (OSError, IndexError, ValueError):
            pass
        todo.extend(tree.get(pid, []))
    return total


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
        started = time.perf_counter()
        proc = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        peak = 0
        while proc.poll() is None:
            peak = max(peak, tree_rss(proc.pid))
            time.sleep(0.1)
        elapsed = time.perf_counter() - started
    if proc.returncode != 0:
        print(f"run failed with exit code {proc.returncode}", file=sys.stderr)
        return 1
    print(
        f"{args.pipeline} + reference, 100 scenarios, --jobs {args.jobs}: peak resident memory of the "
        f"process tree {peak / 2**20:.0f} MiB = {peak / GOAL_BYTES:.2f} x the 1 GiB goal "
        f"({'OK' if peak < GOAL_BYTES else 'over'}); {elapsed:.1f} s"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
