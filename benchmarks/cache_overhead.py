"""Framework overhead per stage when every stage is a response-cache hit.

Records the shipped pipelines once (a canned in-process provider stands in
for a model), then replays them: the time per stage of ``run_pipeline`` in
``replay`` mode (render, key, lookup, parse, records) against a bare
``diskcache`` get of the same entries. Prints medians, the overhead
(replay minus bare get) and the ratio. Goal: overhead under 2 ms per stage.

    python benchmarks/cache_overhead.py [--repeats 200] [--pipelines lera ra]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from lera_flow.cache import ResponseCache
from lera_flow.messages import ReferenceHints
from lera_flow.pipeline.examples import example_inputs
from lera_flow.pipeline.loader import load_pipeline
from lera_flow.pipeline.runner import run_pipeline
from lera_flow.router import ProviderReply, Router, RouterSettings

PLAN = "[locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'), done()]"
MODEL = "openai/bench-vlm"


class CannedModel:
    """A cacheable stand-in for a real provider, used only to record the entries."""

    cacheable = True
    local = False

    def complete(self, request, *, provider: str) -> ProviderReply:  # type: ignore[no-untyped-def]
        if request.output == "plan":
            text = f"Here is the new plan:\n```\n{PLAN}\n```"
        else:
            text = "The cyan block lies on the table next to the red bowl; the gripper is empty. " * 4
        return ProviderReply(text=text, model_id="bench", prompt_tokens=900, completion_tokens=60)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=200)
    parser.add_argument("--pipelines", nargs="+", default=["lera", "lra", "era", "ra", "baseline"])
    args = parser.parse_args()
    inputs = example_inputs().model_copy(
        update={"hints": ReferenceHints(plan=("done()",))}  # ignored by non-reference models
    )
    with tempfile.TemporaryDirectory() as tmp:
        directory = Path(tmp) / "cache"
        recorder = Router(RouterSettings(), ResponseCache(directory, "record"),
                          providers={"openai": CannedModel()})
        pipelines = [load_pipeline(name, default_model=MODEL) for name in args.pipelines]
        for pipeline in pipelines:
            result = run_pipeline(pipeline, inputs, recorder)
            assert result.ok, result.failure
        recorder.cache.close()  # type: ignore[union-attr]

        replay = Router(RouterSettings(), ResponseCache(directory, "replay"))
        import diskcache

        bare = diskcache.Cache(str(directory))
        keys = [k for k in bare.iterkeys()]
        stage_count = sum(len(p.stages) for p in pipelines)
        assert keys and len(keys) <= stage_count  # identical stages across pipelines share a key

        for pipeline in pipelines:  # warm up: templates compiled, schema loaded, hashes cached
            run_pipeline(pipeline, inputs, replay)
        per_stage_replay: list[float] = []
        per_stage_bare: list[float] = []
        for _ in range(args.repeats):
            for pipeline in pipelines:
                started = time.perf_counter()
                result = run_pipeline(pipeline, inputs, replay)
                elapsed = time.perf_counter() - started
                assert result.ok and all(s.cache_hit for s in result.stages)
                per_stage_replay.append(elapsed / len(pipeline.stages))
            started = time.perf_counter()
            for key in keys:
                assert bare.get(key) is not None
            per_stage_bare.append((time.perf_counter() - started) / len(keys))
        bare.close()

    replay_ms = statistics.median(per_stage_replay) * 1e3
    bare_ms = statistics.median(per_stage_bare) * 1e3
    overhead_ms = replay_ms - bare_ms
    print(f"pipelines: {', '.join(args.pipelines)} ({stage_count} stages, {len(keys)} distinct "
          f"entries), repeats: {args.repeats}")
    print(f"bare diskcache get:            median {bare_ms:.3f} ms per stage")
    print(f"run_pipeline, all cache hits:  median {replay_ms:.3f} ms per stage")
    print(f"framework overhead per stage:  median {overhead_ms:.3f} ms (goal < 2 ms): "
          f"{'OK' if overhead_ms < 2.0 else 'OVER'}")
    print(f"ratio replay / bare get:       {replay_ms / bare_ms:.1f}x")


if __name__ == "__main__":
    main()
