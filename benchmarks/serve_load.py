"""Load on ``lera-flow serve``: throughput and latency percentiles against the fake VLM.

The loopback fake VLM sleeps L seconds per call; ``lera-flow serve`` runs as a
child process; C client threads (``ReplanClient``, each replan with a camera
frame) make R replans each. Runs side by side: the limit of calls in flight
equal to C (nothing may be refused or lost) and half of C (the extra calls get
429 + Retry-After and the client retries them), each for every ``--workers``
value, and with ``--before main`` the same from a ``git worktree`` of that
commit (one process: it has no ``--workers``). Prints throughput, p50/p99 and
the goal, throughput >= 0.8 x limit / L.

    python benchmarks/serve_load.py [--before main] [--workers 1 2] [--clients 32] [--requests 200]
        [--latency 0.5] [--pipeline baseline]
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

sys.path.insert(0, str(Path(__file__).resolve().parent))
from before_after import Sides  # noqa: E402

from tests.fakeserver import FakeOpenAIServer, FakeReply  # noqa: E402
from tests.servers import ServerProcess  # noqa: E402
from tests.service.loadgen import PLAN, peak_in_flight, replan_body, run_load  # noqa: E402

TOKEN = "benchmark-token-0123456789abcdef"


def measure(vlm: FakeOpenAIServer, args: argparse.Namespace, limit: int, frame: bytes, tmp: Path,
            sides: Sides, side: str, workers: int) -> bool:
    extra = ["--workers", str(workers)] if workers > 1 else []
    server = ServerProcess(
        "serve", "--model", "openai/bench-vlm", "--api-base", vlm.url, "--cache-mode", "off", "--retries", "0",
        "--max-concurrency", str(limit), "--trace", str(tmp / f"trace-{side}-{workers}-{limit}.jsonl"), *extra,
        env=sides.env(side, {"LERA_FLOW_TOKEN": TOKEN, "OPENAI_API_KEY": "sk-benchmark-key"}),
        cwd=sides.cwd(side),
    ).start()
    try:
        body = replan_body(frame, args.pipeline)
        run_load(server.url, token=TOKEN, clients=min(limit, 4), requests_each=2, body=body, retries=50)  # warm
        before = len(vlm.chat_requests)
        report = run_load(server.url, token=TOKEN, clients=args.clients, requests_each=args.requests, body=body,
                          retries=1000)
        arrivals = [r.at for r in vlm.chat_requests[before:]]
    finally:
        code = server.stop()
    goal = 0.8 * min(limit, args.clients) / args.latency
    where = "at the limit" if limit >= args.clients else "above the limit"
    print(report.line(f"{side}, {workers} process{'es' if workers > 1 else ''}, limit {limit} ({where})"))
    calls_per_replan = len(arrivals) / max(1, report.requests)
    print(f"    goal {goal:.1f}/s (0.8 x {min(limit, args.clients)} / {args.latency:g} s): "
          f"{report.throughput / goal:.2f} of the goal; model calls in flight at most "
          f"{peak_in_flight(arrivals, 0.95 * args.latency)} (limit {limit}); {calls_per_replan:.1f} calls per replan; "
          f"server exit code {code}", flush=True)
    lost = sum(report.failures.values())
    return lost == 0 and code == 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--clients", type=int, default=32)
    parser.add_argument("--requests", type=int, default=200, help="replans per client")
    parser.add_argument("--latency", type=float, default=0.5, help="seconds the fake VLM sleeps per call")
    parser.add_argument("--pipeline", default="baseline", help="baseline: one model call per replan, with the image")
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2], help="serve --workers values")
    parser.add_argument("--before", default=None, metavar="REF",
                        help="also measure one process of a git worktree of REF (e.g. main), side by side")
    args = parser.parse_args()
    sides = Sides(args.before)
    frame = (ROOT / "docs" / "frames" / "tabletop_after_drop.png").read_bytes()
    print(f"fake VLM: {args.latency:g} s per call; {args.clients} clients x {args.requests} replans "
          f"(pipeline {args.pipeline}, a {len(frame):,}-byte frame each); {os.cpu_count()} CPUs", flush=True)
    ok = True
    runs = [("before", 1)] if args.before else []
    runs += [("after", workers) for workers in args.workers]
    try:
        with FakeOpenAIServer(FakeReply.of(f"[{PLAN}]", delay_s=args.latency)) as vlm, \
                tempfile.TemporaryDirectory() as tmp:
            for limit in (args.clients, max(1, args.clients // 2)):
                for side, workers in runs:
                    ok = measure(vlm, args, limit, frame, Path(tmp), sides, side, workers) and ok
    finally:
        sides.close()
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
