"""Replay truth: a recorded run against a stochastic model replays bit-for-bit.

A loopback OpenAI-compatible server answers each call with one of three plans
at random (0.2 s per call). ``lera-flow run --env tabletop --pipeline ra
--model openai/fake-vlm --tasks 1 --runs 12 --max-concurrency 8 --cache-mode
record`` into a fresh cache, then the same command with ``--cache-mode replay``
(and ``--max-concurrency 1 --jobs 1``). Prints the recorded and replayed SR,
the number of episodes that differ (goal: 0), and the provider requests the
server received against the model calls the episodes made (goal: equal, and
no request during the replay).

    python benchmarks/replay_truth.py [--runs 12] [--jobs 2] [--cache-scope episode]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))
from concurrency import load_fakeserver  # noqa: E402

LERA_FLOW = [sys.executable, "-m", "lera_flow"]
PLANS = [
    "[locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'), done()]",
    "[pick('cyan block'), locate('red bowl'), place('red bowl'), done()]",  # no locate: a stale pose
    "[done()]",  # gives up
]


def episodes(run_dir: Path) -> list[dict]:
    """The run's episodes without clock readings and cache flags, sorted by (task, run)."""
    drop = {"latency_s", "recorded_latency_s", "wall_time_s", "cache_hit", "cache_hits"}

    def clean(value):  # type: ignore[no-untyped-def]
        if isinstance(value, dict):
            return {k: clean(v) for k, v in value.items() if k not in drop}
        return [clean(v) for v in value] if isinstance(value, list) else value

    lines = (run_dir / "episodes.jsonl").read_text().splitlines()
    return sorted((clean(json.loads(line)) for line in lines if line.strip()), key=lambda e: (e["task"], e["run"]))


def run(mode: str, url: str, cache: Path, out: Path, args: argparse.Namespace, *extra: str) -> dict:
    command = [*LERA_FLOW, "run", "--env", "tabletop", "--pipeline", "ra", "--model", "openai/fake-vlm",
               "--api-base", url, "--tasks", "1", "--runs", str(args.runs), "--cache-mode", mode,
               "--cache-dir", str(cache), "--cache-scope", args.cache_scope, "--out", str(out),
               "--no-progress", "--json", *extra]
    env = {**os.environ, "OPENAI_API_KEY": "sk-fake-key-for-the-loopback-server"}
    done = subprocess.run(command, cwd=ROOT, env=env, capture_output=True, text=True, timeout=900)
    if done.returncode not in (0, 1):
        raise SystemExit(f"{' '.join(command)} exited {done.returncode}:\n{done.stderr}")
    return json.loads(done.stdout)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=12)
    parser.add_argument("--jobs", type=int, default=2, help="worker processes while recording")
    parser.add_argument("--cache-scope", default="episode", choices=("episode", "prompt"))
    args = parser.parse_args()
    fakeserver = load_fakeserver()
    with tempfile.TemporaryDirectory() as tmp, fakeserver.FakeOpenAIServer(
            fakeserver.stochastic(PLANS, delay_s=0.2)) as server:
        base = Path(tmp)
        recorded = run("record", server.url, base / "cache", base / "recorded", args,
                       "--max-concurrency", "8", "--jobs", str(args.jobs))
        requests = len(server.chat_requests)
        replayed = run("replay", server.url, base / "cache", base / "replayed", args,
                       "--max-concurrency", "1", "--jobs", "1")
        replay_requests = len(server.chat_requests) - requests
        a, b = episodes(base / "recorded"), episodes(base / "replayed")
        differing = sum(x != y for x, y in zip(a, b)) + abs(len(a) - len(b))
    sr = [r["summary"]["rows"][0]["metrics"]["SR"]["value"] for r in (recorded, replayed)]
    calls = recorded["summary"]["model_calls"]
    print(f"cache scope: {args.cache_scope}; {args.runs} runs of tabletop task 1, pipeline ra, stochastic model")
    print(f"recorded SR {sr[0]:.1f}, replayed SR {sr[1]:.1f}; episodes that differ: {differing} of {len(a)}")
    print(f"record: {recorded['model_calls']}; the server received {requests} requests")
    print(f"replay: {replayed['model_calls']}; the server received {replay_requests} requests")
    ok = differing == 0 and replay_requests == 0 and (args.cache_scope == "prompt" or requests == calls)
    print("OK" if ok else "FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
