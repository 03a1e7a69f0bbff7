"""Voting benchmark: `ra` against `ra-vote` (5 samples, majority) on a stochastic model.

A loopback model server answers every Replan prompt with the right recovery
plan with probability 0.5 and with one of four different wrong plans
otherwise (``tests/evaluation/stochastic_vlm.py``). Tabletop task 1, the first
place always drops (``drop_probability=1``, ``drop_places=1``), one replan
allowed (``max_replans=1``): an episode succeeds exactly when the plan that
goes on is the right one. Prints SR with its 95% bootstrap interval, the
model calls and the votes that overruled the first answer for each pipeline,
and the exact chance that a plurality of 5 picks the right plan (70.8%).

    python benchmarks/voting.py [--runs 80] [--seed 0] [--jobs 1]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.evaluation.stochastic_vlm import StochasticReplanner, plurality_win_probability  # noqa: E402
from tests.fakeserver import FakeOpenAIServer  # noqa: E402


def run(pipeline: str, runs: int, seed: int, jobs: int, out: Path) -> dict:  # type: ignore[type-arg]
    from lera_flow.cli import main as cli

    responder = StochasticReplanner(seed=seed)
    with FakeOpenAIServer(responder) as server, contextlib.redirect_stdout(io.StringIO()):
        code = cli([
            "run", "--env", "tabletop", "--env-opt", "drop_probability=1", "--env-opt", "drop_places=1",
            "--agent-opt", "max_replans=1", "--pipeline", pipeline, "--model", "openai/fake-vlm",
            "--tasks", "1", "--runs", str(runs), "--jobs", str(jobs), "--max-concurrency", "8",
            "--api-base", server.url, "--retries", "0", "--timeout", "30", "--cache-mode", "off",
            "--no-progress", "--out", str(out),
        ])
        requests = len(server.chat_requests)
    if code not in (0, 1):
        raise SystemExit(f"lera-flow run {pipeline} exited {code}")
    row = json.loads((out / "summary.json").read_text())["rows"][0]
    return {"row": row, "requests": requests}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=80, help="runs of task 1 per pipeline")
    parser.add_argument("--seed", type=int, default=0, help="seed of the fake model's answers")
    parser.add_argument("--jobs", type=int, default=1, help="worker processes")
    args = parser.parse_args()
    os.environ.setdefault("OPENAI_API_KEY", "sk-fake-key-for-the-loopback-server")
    print(f"tabletop task 1, {args.runs} runs, forced drop, one replan; the model is right with p = 0.5, "
          f"else one of 4 wrong plans (seed {args.seed})")
    print(f"{'pipeline':<8} {'SR %':>6} {'95% interval':>15} {'successes':>9} {'calls':>6} {'server saw':>10} "
          f"{'votes':>5} {'overruled':>9}")
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        for pipeline in ("ra", "ra-vote"):
            got = run(pipeline, args.runs, args.seed, args.jobs, Path(tmp) / pipeline)
            row, usage = got["row"], got["row"]["usage"]
            sr = row["metrics"]["SR"]
            results[pipeline] = sr["value"]
            print(f"{pipeline:<8} {sr['value']:>6.1f} {'[%.1f, %.1f]' % (sr['low'], sr['high']):>15} "
                  f"{row['successes']:>5}/{row['episodes']:<3} {usage['model_calls']:>6} {got['requests']:>10} "
                  f"{usage['votes']:>5} {usage['vote_overruled']:>9}", flush=True)
    expected = 100 * plurality_win_probability()
    print(f"expected: ra 50.0%, ra-vote {expected:.1f}% (exact plurality-of-5 odds, ties to the first drawn)")
    print(f"ra-vote - ra = {results['ra-vote'] - results['ra']:+.1f} points")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
