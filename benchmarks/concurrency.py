"""Concurrency benchmark: do model calls overlap across worker processes?

N tabletop episodes (task 1; the first place always drops, so each episode
makes exactly one replan call) run with the ``ra`` pipeline against the
loopback fake OpenAI-compatible server, which sleeps L seconds per call.
Prints the speed-up of ``--jobs N`` over ``--jobs 1`` for N = 1, 2, 4, 8
(goal: at least 0.8 N up to the provider limit). "episodes" times start when
every worker is ready; "end to end" includes starting the workers.

    python benchmarks/concurrency.py [--latency 2.0] [--max-concurrency 8] [--n 1 2 4 8]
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


def _fakeserver():  # type: ignore[no-untyped-def]
    spec = importlib.util.spec_from_file_location("lera_flow_fakeserver", ROOT / "tests" / "fakeserver.py")
    module = importlib.util.module_from_spec(spec)  # type: ignore[arg-type]
    assert spec is not None and spec.loader is not None
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def in_flight(arrivals: list[float], latency: float) -> int:
    """Most calls the server held at once (each is held ``latency`` seconds)."""
    return max((sum(1 for b in arrivals if a <= b < a + latency) for a in arrivals), default=0)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--latency", type=float, default=2.0, help="seconds the server sleeps per call")
    parser.add_argument("--max-concurrency", type=int, default=8, help="provider limit (calls in flight)")
    parser.add_argument("--n", type=int, nargs="+", default=[1, 2, 4, 8])
    args = parser.parse_args()

    from lera_flow.envs.tabletop.tasks import TASKS
    from lera_flow.evaluation.harness import RunRequest, execute_run

    fakeserver = _fakeserver()
    plan = str(TASKS[0].plan)
    os.environ.setdefault("OPENAI_API_KEY", "sk-fake-key-for-the-loopback-server")
    server = fakeserver.FakeOpenAIServer(fakeserver.FakeReply.of(plan, delay_s=args.latency)).start()
    print(f"fake server {server.url}: {args.latency:g} s per call; provider limit {args.max_concurrency}; "
          f"{os.cpu_count()} CPUs")
    print(f"{'N':>3} {'calls':>5} {'jobs 1 (s)':>10} {'jobs N (s)':>10} {'speed-up':>8} {'goal':>6} "
          f"{'max in flight':>13} {'end-to-end jobs 1/N (s)':>24} {'e2e speed-up':>12}")
    try:
        with tempfile.TemporaryDirectory() as tmp:
            for n in args.n:
                times = {}
                for jobs in (1, n):
                    if jobs in times:
                        continue
                    before = len(server.chat_requests)
                    outcome = execute_run(RunRequest(
                        env="tabletop", env_options={"drop_probability": 1.0, "drop_places": 1},
                        pipelines=["ra"], models=["openai/fake-vlm"], tasks="1", runs=n, jobs=jobs,
                        out=str(Path(tmp) / f"n{n}-jobs{jobs}"), progress=False,
                        router={"cache_mode": "off", "api_base": server.url, "timeout_s": 30.0,
                                "retries": 0, "max_concurrency": args.max_concurrency},
                    ))
                    arrivals = [r.at for r in server.chat_requests[before:]]
                    times[jobs] = (outcome.episodes_s, outcome.elapsed_s, len(arrivals),
                                   in_flight(arrivals, args.latency))
                    assert outcome.summary.rows[0].successes == n, "every episode should succeed"
                t1, e1, calls, _ = times[1]
                tn, en, _, peak = times[n]
                goal = 0.8 * min(n, args.max_concurrency)
                print(f"{n:>3} {calls:>5} {t1:>10.2f} {tn:>10.2f} {t1 / tn:>7.2f}x {goal:>5.1f}x "
                      f"{peak:>13} {e1:>11.2f} / {en:>10.2f} {e1 / en:>11.2f}x", flush=True)
    finally:
        server.stop()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
