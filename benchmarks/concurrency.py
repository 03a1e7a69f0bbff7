"""Concurrency benchmark: calls in flight independent of processes, start-up included.

End to end (the ``lera-flow run`` command from start to exit, ``--jobs 2``),
against a loopback model server that sleeps L per call, it prints the rows of
issue 22's table, each with its goal:

- ``ra``: tabletop ``ra`` on 50 episodes (task 1, drops as the protocol has
  them), ``--max-concurrency 8`` against ``1`` at L = 0.5 s (goal 5x);
- one-call episodes: 8 x N episodes that each make exactly one call (the
  first place always drops) for N in {8, 32, 64} and L in {0.5, 2} s: wall
  time against the latency-bound sequential time (calls x L); goal 0.8 N
  (5x for N = 8 at L = 0.5 s); the most calls the server held at once and the
  peak memory of the run's process tree (summed RSS, and PSS, which splits a
  shared page between its processes; goal: at most 1.5 GiB at N = 64);
- ``oracle``: the 100 tabletop scenarios with no replanner (goal 5 s).

With ``--before main`` every row also runs from a ``git worktree`` of that
commit, side by side, in the same run (``before_after.py``).

    python benchmarks/concurrency.py [--before main] [--n 8 32 64] [--latency 0.5 2] [--jobs 2]
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from before_after import Sides  # noqa: E402
from process_tree import run_sampled  # noqa: E402

from tests.service.loadgen import peak_in_flight  # noqa: E402  (the sweep the load tests use)

MEMORY_GOAL = 1.5 * 2**30
HEADER = (f"{'row':<28} {'side':<6} {'calls':>5} {'wall (s)':>8} {'calls x L':>9} {'speed-up':>8} {'goal':>6} "
          f"{'in flight':>9} {'peak RSS':>9} {'peak PSS':>9}")


def load_fakeserver():  # type: ignore[no-untyped-def]
    """tests/fakeserver.py as a module (benchmarks do not import the tests package)."""
    spec = importlib.util.spec_from_file_location("lera_flow_fakeserver", ROOT / "tests" / "fakeserver.py")
    module = importlib.util.module_from_spec(spec)  # type: ignore[arg-type]
    assert spec is not None and spec.loader is not None
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def goal(n: int, latency: float) -> float:
    return 5.0 if (n == 8 and latency == 0.5) else 0.8 * n


class Bench:
    def __init__(self, sides: Sides, jobs: int, tmp: Path) -> None:
        self.sides, self.jobs, self.tmp = sides, jobs, tmp
        self.fakeserver = load_fakeserver()
        from lera_flow.envs.tabletop.tasks import TASKS

        self.plan = str(TASKS[0].plan)
        self.env = {**os.environ, "OPENAI_API_KEY": "sk-fake-key-for-the-loopback-server"}
        self.failed = False
        self.runs = 0

    def run(self, side: str, args: list[str], latency: float | None) -> tuple[float, list[float], int, int] | None:
        """One ``lera-flow run``: (wall, call arrivals, peak RSS, peak PSS), or None if it failed."""
        self.runs += 1
        out = ["--out", str(self.tmp / f"run-{self.runs}"), "--jobs", str(self.jobs), "--no-progress",
               "--cache-mode", "off"]
        server = None
        if latency is not None:
            server = self.fakeserver.FakeOpenAIServer(self.fakeserver.FakeReply.of(self.plan, delay_s=latency)).start()
            out += ["--model", "openai/fake-vlm", "--api-base", server.url, "--timeout", "60", "--retries", "0"]
        try:
            command = [*self.sides.lera_flow(), "run", "--env", "tabletop", *args, *out]
            code, wall, peak, pss, err = run_sampled(command, env=self.sides.env(side, self.env),
                                                     cwd=self.sides.cwd(side))
            arrivals = [r.at for r in server.chat_requests] if server is not None else []
        finally:
            if server is not None:
                server.stop()
        if code not in (0, 1):  # 1: the run had failed episodes to report (not a crash)
            print(f"run failed (exit {code}):\n{err}", file=sys.stderr)
            self.failed = True
            return None
        return wall, arrivals, peak, pss

    @staticmethod
    def line(row: str, side: str, calls: int, wall: float, ideal: float | None, speedup: float | None,
             target: str, in_flight: int | str, peak: int, pss: int) -> None:
        ideal_s = f"{ideal:>9.1f}" if ideal is not None else f"{'-':>9}"
        speed_s = f"{speedup:>7.2f}x" if speedup is not None else f"{'-':>8}"
        print(f"{row:<28} {side:<6} {calls:>5} {wall:>8.2f} {ideal_s} {speed_s} {target:>6} {in_flight:>9} "
              f"{peak / 2**20:>5.0f} MiB {pss / 2**20:>5.0f} MiB", flush=True)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, nargs="+", default=[8, 32, 64], help="--max-concurrency values")
    parser.add_argument("--latency", type=float, nargs="+", default=[0.5, 2.0], help="server seconds per call")
    parser.add_argument("--jobs", type=int, default=2, help="worker processes")
    parser.add_argument("--before", default=None, metavar="REF",
                        help="also run every row from a git worktree of REF (e.g. main), side by side")
    parser.add_argument("--rows", nargs="+", default=["ra", "one-call", "oracle"], help="which rows")
    args = parser.parse_args()

    sides = Sides(args.before)
    print(f"{os.cpu_count()} CPUs, --jobs {args.jobs}; sides: {', '.join(sides.names)}"
          + (f" (before = {args.before})" if args.before else ""))
    print(HEADER)
    try:
        with tempfile.TemporaryDirectory() as tmp:
            bench = Bench(sides, args.jobs, Path(tmp))
            if "ra" in args.rows:
                for side in sides.names:
                    results = {}
                    for n in (1, 8):
                        got = bench.run(side, ["--pipeline", "ra", "--tasks", "1", "--runs", "50",
                                               "--max-concurrency", str(n)], 0.5)
                        if got is not None:
                            results[n] = got
                            wall, arrivals, peak, pss = got
                            bench.line(f"ra 50 ep, L 0.5, N {n}", side, len(arrivals), wall, len(arrivals) * 0.5,
                                       None, "", peak_in_flight(arrivals, 0.5), peak, pss)
                    if len(results) == 2:
                        print(f"    {side}: N 8 vs N 1: {results[1][0] / results[8][0]:.2f}x (goal 5x)", flush=True)
            if "one-call" in args.rows:
                for latency in args.latency:
                    for n in args.n:
                        for side in sides.names:
                            got = bench.run(side, ["--env-opt", "drop_probability=1", "--env-opt", "drop_places=1",
                                                   "--pipeline", "ra", "--tasks", "1", "--runs", str(8 * n),
                                                   "--max-concurrency", str(n)], latency)
                            if got is None:
                                continue
                            wall, arrivals, peak, pss = got
                            ideal = len(arrivals) * latency
                            bench.line(f"{8 * n} one-call ep, L {latency:g}, N {n}", side, len(arrivals), wall,
                                       ideal, ideal / wall, f"{goal(n, latency):.1f}x",
                                       peak_in_flight(arrivals, latency), peak, pss)
                            if n == 64:
                                verdict = "meets" if pss <= MEMORY_GOAL else "is over"
                                print(f"    peak memory (proportional) {pss / 2**30:.2f} GiB {verdict} the 1.5 GiB "
                                      f"goal (summed RSS: {peak / 2**30:.2f} GiB)", flush=True)
            if "oracle" in args.rows:
                for side in sides.names:
                    got = bench.run(side, ["--pipeline", "none", "--model", "reference", "--tasks", "all",
                                           "--runs", "10"], None)
                    if got is not None:
                        wall, _, peak, pss = got
                        bench.line("oracle, 100 scenarios", side, 0, wall, None, None, "5 s", "-", peak, pss)
    finally:
        sides.close()
    return 1 if bench.failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
