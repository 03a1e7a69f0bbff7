"""Memory of a process and all its descendants, read from /proc (Linux), for benchmarks.

``tree_rss`` sums resident set sizes, which counts a page shared by several
processes (a fork server's imports, copy-on-write after a fork) once per
process; ``tree_pss`` sums proportional set sizes, which split each shared page
between its sharers, so the sum is what the tree really occupies."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from tests.evaluation.processes import descendants  # noqa: E402  (the /proc walk the process tests use)


def _tree(root: int) -> set[int]:
    return {root} | descendants(root)


def tree_rss(root: int) -> int:
    """Summed resident bytes of ``root`` and all its descendants."""
    page, total = os.sysconf("SC_PAGE_SIZE"), 0
    for pid in _tree(root):
        try:
            total += int(Path(f"/proc/{pid}/statm").read_text().split()[1]) * page
        except (OSError, IndexError, ValueError):
            pass
    return total


def tree_pss(root: int) -> int:
    """Summed proportional set size of ``root`` and its descendants (shared pages split)."""
    total = 0
    for pid in _tree(root):
        try:
            for line in Path(f"/proc/{pid}/smaps_rollup").read_text().splitlines():
                if line.startswith("Pss:"):
                    total += int(line.split()[1]) * 1024
                    break
        except (OSError, IndexError, ValueError):
            pass
    return total


def run_sampled(command: list[str], *, env: dict[str, str] | None = None,
                cwd: str | None = None) -> tuple[int, float, int, int, str]:
    """Run ``command``; (exit code, wall seconds, peak tree RSS, peak tree PSS, stderr tail)."""
    started = time.perf_counter()
    proc = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env, text=True,
                            cwd=cwd)
    peak_rss = peak_pss = samples = 0
    while proc.poll() is None:
        peak_rss = max(peak_rss, tree_rss(proc.pid))
        if samples % 5 == 0:  # smaps_rollup is slower to read: every 0.5 s
            peak_pss = max(peak_pss, tree_pss(proc.pid))
        samples += 1
        time.sleep(0.1)
    err = proc.stderr.read() if proc.stderr else ""
    return proc.returncode, time.perf_counter() - started, peak_rss, peak_pss, err[-2000:]
