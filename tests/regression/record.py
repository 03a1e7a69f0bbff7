"""Re-record the regression cassettes: ``python -m tests.regression.record [NAME ...]``.

For each recording in ``recordings.RECORDINGS`` (or those named): start the
loopback fake OpenAI server answering as the simulated VLM, run
``lera-flow run ... --cache-mode record`` into a fresh cache, ``lera-flow cache
export`` it to ``tests/cassettes/NAME.cassette.jsonl``, then import that
cassette into another fresh cache, replay the same run offline in-process and
check it reproduces the recorded episodes before writing the expected files. ``--serve``
only starts the server, for running those commands by hand.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

from lera_flow.cli import main as lera_flow

from tests.fakeserver import FakeOpenAIServer
from tests.regression import expected, simulated_vlm
from tests.regression.recordings import FAKE_API_KEY, RECORDINGS, Recording, recording


class RecordingFailed(RuntimeError):
    """A recording could not be made or does not replay to the same episodes."""


@contextmanager
def fake_key() -> Iterator[None]:
    """OPENAI_API_KEY set to the distinctive fake key (workers inherit it)."""
    old = os.environ.get("OPENAI_API_KEY")
    os.environ["OPENAI_API_KEY"] = FAKE_API_KEY
    try:
        yield
    finally:
        if old is None:
            os.environ.pop("OPENAI_API_KEY", None)
        else:
            os.environ["OPENAI_API_KEY"] = old


def _cli(args: list[str]) -> None:
    code = lera_flow(args)
    if code != 0:
        raise RecordingFailed(f"`lera-flow {' '.join(args)}` exited with {code}")


def record_one(rec: Recording, workdir: Path, *, server: FakeOpenAIServer, jobs: int) -> dict[str, int]:
    """Record, export, replay and write the expected files of ``rec``; returns counts."""
    base = workdir / rec.name
    before = len(server.chat_requests)
    _cli(rec.run_args(mode="record", cache_dir=base / "cache-record", out=base / "recorded",
                      api_base=server.url, jobs=jobs))
    requests = server.chat_requests[before:]
    bad_auth = [r for r in requests if r.headers.get("authorization") != f"Bearer {FAKE_API_KEY}"]
    if bad_auth:
        raise RecordingFailed(f"{len(bad_auth)} requests did not carry the fake API key")
    _cli(["cache", "export", "--cache-dir", str(base / "cache-record"), str(rec.cassette)])
    _cli(["cache", "import", "--cache-dir", str(base / "cache-replay"), str(rec.cassette)])
    # Replayed in this process (--jobs 1), as the tests do: this also shows the episodes do not
    # depend on how they were spread over worker processes while recording.
    _cli(rec.run_args(mode="replay", cache_dir=base / "cache-replay", out=base / "replayed",
                      api_base=server.url, jobs=1))  # the recording's address; replay never connects

    recorded = expected.run_episodes(base / "recorded", ignore=expected.CACHE_KEYS)
    replayed = expected.run_episodes(base / "replayed", ignore=expected.CACHE_KEYS)
    problem = expected.first_difference(recorded, replayed, "episodes")
    problem = problem or expected.first_difference(
        expected.run_summary(base / "recorded", ignore=expected.CACHE_KEYS),
        expected.run_summary(base / "replayed", ignore=expected.CACHE_KEYS), "summary")
    if problem:
        raise RecordingFailed(f"{rec.name}: the replay differs from the recording at {problem}")

    episodes = expected.run_episodes(base / "replayed")
    rec.expected_episodes.write_text(expected.dump_episodes(episodes), encoding="utf-8")
    rec.expected_summary.write_text(
        expected.dump_summary(expected.run_summary(base / "replayed")), encoding="utf-8")
    stages = [s for e in episodes for r in e["replans"] for s in r["result"]["stages"]]
    return {
        "episodes": len(episodes),
        "successes": sum(1 for e in episodes if e["success"]),
        "replans": sum(len(e["replans"]) for e in episodes),
        "model_calls": sum(s["attempts"] for s in stages),
        "server_requests": len(requests),
        "reasks": sum(len(s["parse_errors"]) for s in stages),
        "invalid_plans": sum(1 for e in episodes if e["failure"] == "invalid_plan"),
        "cassette_bytes": rec.cassette.stat().st_size,
    }


def serve() -> int:
    with FakeOpenAIServer(simulated_vlm.responder) as server:
        print(f"simulated VLM at api_base {server.url} (model string openai/sim-vlm); Ctrl-C stops it")
        try:
            while True:
                time.sleep(3600)
        except KeyboardInterrupt:
            return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m tests.regression.record", description=__doc__.split("\n\n")[0])
    parser.add_argument("names", nargs="*", help=f"recordings to redo (default: all of {', '.join(r.name for r in RECORDINGS)})")
    parser.add_argument("--jobs", type=int, default=2, help="worker processes per run (default 2)")
    parser.add_argument("--keep", metavar="DIR", help="keep the run directories and caches under DIR")
    parser.add_argument("--serve", action="store_true", help="only run the simulated VLM server")
    args = parser.parse_args(argv)
    if args.serve:
        return serve()
    chosen = [recording(n) for n in args.names] if args.names else list(RECORDINGS)
    with tempfile.TemporaryDirectory(prefix="lera-record-") as tmp, fake_key(), \
            FakeOpenAIServer(simulated_vlm.responder) as server:
        workdir = Path(args.keep) if args.keep else Path(tmp)
        for rec in chosen:
            started = time.perf_counter()
            counts = record_one(rec, workdir, server=server, jobs=args.jobs)
            listed = ", ".join(f"{k} {v}" for k, v in counts.items())
            print(f"recorded {rec.name} in {time.perf_counter() - started:.0f} s: {listed}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
