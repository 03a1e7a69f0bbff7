"""Concurrency benchmark: calls in flight independent of processes, start-up included.

For N in {8, 32, 64} and a loopback model server that sleeps L in {0.5, 2} s
per call, ``lera-flow run`` (2 worker processes, ``--max-concurrency N``)
runs 8 x N tabletop episodes that each make exactly one call (pipeline ``ra``;
the first place always drops). Prints the wall time end to end (the command
from start to exit), the latency-bound sequential time (calls x L), their
ratio (goal: at least 0.8 N for L = 2 s up to N = 64, at least 5x for N = 8
at L = 0.5 s), the most calls the server held at once, and the peak memory of
the run's whole process tree: summed RSS, and proportional (PSS: a page shared
by several processes, such as the fork server's imports, is split between
them; goal: at most 1.5 GiB at N = 64).

    python benchmarks/concurrency.py [--n 8 32 64] [--latency 0.5 2] [--jobs 2]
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
from process_tree import run_sampled  # noqa: E402

from tests.service.loadgen import peak_in_flight  # noqa: E402  (the sweep the load tests use)

MEMORY_GOAL = 1.5 * 2**30


def _fakeserver():  # type: ignore[no-untyped-def]
    spec = importlib.util.spec_from_file_location("lera_flow_fakeserver", ROOT / "tests" / "fakeserver.py")
    module = importlib.util.module_from_spec(spec)  # type: ignore[arg-type]
    assert spec is not None and spec.loader is not None
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def goal(n: int, latency: float) -> float:
    return 5.0 if (n == 8 and latency == 0.5) else 0.8 * n


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, nargs="+", default=[8, 32, 64], help="--max-concurrency values")
    parser.add_argument("--latency", type=float, nargs="+", default=[0.5, 2.0], help="server seconds per call")
    parser.add_argument("--jobs", type=int, default=2, help="worker processes")
    args = parser.parse_args()

    from lera_flow.envs.tabletop.tasks import TASKS

    fakeserver = _fakeserver()
    plan = str(TASKS[0].plan)
    env = {**os.environ, "OPENAI_API_KEY": "sk-fake-key-for-the-loopback-server"}
    print(f"{os.cpu_count()} CPUs, --jobs {args.jobs}; each episode makes exactly one call")
    print(f"{'N':>3} {'L (s)':>5} {'calls':>5} {'wall (s)':>8} {'calls x L (s)':>13} {'speed-up':>8} "
          f"{'goal':>6} {'in flight':>9} {'peak RSS':>9} {'peak PSS':>9}")
    failed = False
    with tempfile.TemporaryDirectory() as tmp:
        for latency in args.latency:
            for n in args.n:
                server = fakeserver.FakeOpenAIServer(fakeserver.FakeReply.of(plan, delay_s=latency)).start()
                try:
                    command = [
                        sys.executable, "-m", "lera_flow", "run", "--env", "tabletop",
                        "--env-opt", "drop_probability=1", "--env-opt", "drop_places=1",
                        "--pipeline", "ra", "--model", "openai/fake-vlm", "--tasks", "1", "--runs", str(8 * n),
                        "--jobs", str(args.jobs), "--max-concurrency", str(n), "--api-base", server.url,
                        "--timeout", "60", "--retries", "0", "--cache-mode", "off", "--no-progress",
                        "--out", str(Path(tmp) / f"n{n}-l{latency}"),
                    ]
                    code, wall, peak, pss, err = run_sampled(command, env=env)
                    arrivals = [r.at for r in server.chat_requests]
                finally:
                    server.stop()
                if code != 0:
                    print(f"run failed (exit {code}):\n{err}", file=sys.stderr)
                    failed = True
                    continue
                ideal = len(arrivals) * latency
                speedup = ideal / wall
                print(f"{n:>3} {latency:>5g} {len(arrivals):>5} {wall:>8.2f} {ideal:>13.1f} {speedup:>7.2f}x "
                      f"{goal(n, latency):>5.1f}x {peak_in_flight(arrivals, latency):>9} "
                      f"{peak / 2**20:>6.0f} MiB {pss / 2**20:>6.0f} MiB", flush=True)
                if n == 64:
                    verdict = "meets" if pss <= MEMORY_GOAL else "is over"
                    print(f"    peak memory (proportional) {pss / 2**30:.2f} GiB {verdict} the 1.5 GiB goal "
                          f"(summed RSS, which counts shared pages once per process: {peak / 2**30:.2f} GiB)")
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
