"""Per-call CPU benchmark: the client CPU one litellm call costs lera-flow (issue 22, item 4).

A loopback OpenAI fake (``tests/fakeserver.py``) runs in its own process, so the CPU
measured (``time.process_time()`` of the client process, every thread, which stays
robust when the machine is busy) is the client's alone: lera-flow's provider, litellm,
the OpenAI client and httpx. Each side warms up, then makes ``--calls`` calls per round,
for a model litellm cannot price (a local server) and one it can (``gpt-4o-mini``).
Rounds alternate between the sides, and the median round is printed.

    python benchmarks/call_cpu.py [--before <commit>] [--calls 200] [--rounds 3] [--profile 15]

With ``--before`` the same loop also runs from a ``git worktree`` of that commit
(``before_after.py``), side by side, in one run; ``--profile N`` prints the top N
entries of a cProfile of one round per side (the calling thread only).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))
from before_after import Sides  # noqa: E402

GOAL_MS = 10.0
MODELS = ("openai/local-vlm", "openai/gpt-4o-mini")

SERVER = textwrap.dedent("""
    import importlib.util, sys, time
    spec = importlib.util.spec_from_file_location("fakeserver", sys.argv[1])
    module = importlib.util.module_from_spec(spec); sys.modules["fakeserver"] = module
    spec.loader.exec_module(module)
    server = module.FakeOpenAIServer(module.FakeReply(text="[locate('red block'), done()]",
                                                      prompt_tokens=650, completion_tokens=40)).start()
    print(server.url, flush=True)
    sys.stdin.read()
""")

CLIENT = textwrap.dedent("""
    import cProfile, io, json, pstats, sys, time
    from lera_flow.messages import ChatMessage
    from lera_flow.router.litellm_provider import LiteLLMProvider, import_litellm, warm_litellm
    from lera_flow.router.request import CompletionRequest
    from lera_flow.router.settings import RouterSettings

    url, model, calls, profile = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
    provider = LiteLLMProvider(RouterSettings(api_base=url, api_key="sk-bench", cache_mode="off"))
    text = "You are a robot. Describe what went wrong and give a new plan. " * 30
    request = CompletionRequest(stage="replan", stage_spec="replan", output="plan", model=model,
                                messages=(ChatMessage.of_text("user", text),))
    import_litellm(); warm_litellm()
    for _ in range(20):
        reply = provider.complete(request, provider="openai")
    start = time.process_time()
    for _ in range(calls):
        reply = provider.complete(request, provider="openai")
    time.sleep(0.3)  # litellm's log tasks (if any) finish on its thread pool
    ms = (time.process_time() - start) * 1000 / calls
    top = ""
    if profile:
        prof = cProfile.Profile(); prof.enable()
        for _ in range(calls):
            provider._complete(request, "openai")
        prof.disable()
        out = io.StringIO(); pstats.Stats(prof, stream=out).sort_stats("cumulative").print_stats(profile)
        top = out.getvalue()
    print(json.dumps({"ms": ms, "cost": reply.cost_usd, "profile": top}))
""")


def one_round(sides: Sides, side: str, url: str, model: str, calls: int, profile: int) -> dict:
    env = sides.env(side, dict(os.environ))
    out = subprocess.run([sys.executable, "-c", CLIENT, url, model, str(calls), str(profile)], env=env,
                         cwd=sides.cwd(side), capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--before", help="a commit to measure side by side (e.g. main)")
    parser.add_argument("--calls", type=int, default=200)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--profile", type=int, default=0, help="print the top N profile entries per side")
    args = parser.parse_args()
    server = subprocess.Popen([sys.executable, "-c", SERVER, str(ROOT / "tests" / "fakeserver.py")],
                              stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    sides = Sides(args.before)
    try:
        url = server.stdout.readline().strip()  # type: ignore[union-attr]
        results: dict[tuple[str, str], list[float]] = {}
        costs: dict[tuple[str, str], object] = {}
        for _ in range(args.rounds):
            for model in MODELS:
                for side in sides.names:
                    result = one_round(sides, side, url, model, args.calls, 0)
                    results.setdefault((side, model), []).append(result["ms"])
                    costs[(side, model)] = result["cost"]
        print(f"{'model':<22} {'side':<6} {'CPU ms per call (median)':>24} {'rounds':>22} {'cost':>10} "
              f"{'goal':>6}")
        for model in MODELS:
            for side in sides.names:
                runs = results[(side, model)]
                print(f"{model:<22} {side:<6} {statistics.median(runs):>24.2f} "
                      f"{' '.join(f'{r:.1f}' for r in runs):>22} {costs[(side, model)]!s:>10} "
                      f"{'<=' + format(GOAL_MS, 'g'):>6}")
        if args.profile:
            for side in sides.names:
                print(f"\n## profile, {side}, {MODELS[0]} ({args.calls} calls)\n")
                print(one_round(sides, side, url, MODELS[0], args.calls, args.profile)["profile"])
    finally:
        sides.close()
        server.stdin.close()  # type: ignore[union-attr]
        server.wait(10)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
