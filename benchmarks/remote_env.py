"""Overhead per environment call of ``--env remote`` against the in-process environment, on loopback.

Runs the same tabletop scenarios twice in one process, side by side: in-process
(``--env tabletop``) and through ``lera-flow serve-env tabletop`` in a child
process (``--env remote``), ``--jobs 1``, for the Oracle (no replanning: reset,
actions, goals) and for ``lera`` with the reference replanner (frames and hints
cross the wire too). Prints the time per episode, the HTTP calls made, the
overhead per call ((remote - local) / calls) and the ratio remote / local; the
records of both runs must be identical.

    python benchmarks/remote_env.py [--tasks all] [--runs 3]
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from lera_flow.envs.remote.env import RemoteEnv  # noqa: E402
from lera_flow.evaluation.harness import execute_run
from lera_flow.evaluation.run_spec import RunSpec  # noqa: E402
from tests.servers import ServerProcess  # noqa: E402

IGNORED = ("env", "env_options", "wall_time_s", "latency_s")


def comparable(records: list) -> list:
    def strip(value):  # type: ignore[no-untyped-def]
        if isinstance(value, dict):
            return {k: strip(v) for k, v in value.items() if k not in IGNORED}
        if isinstance(value, list):
            return [strip(v) for v in value]
        return value

    return [strip(json.loads(r.model_dump_json())) for r in sorted(records, key=lambda r: r.key)]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", default="all")
    parser.add_argument("--runs", type=int, default=3)
    args = parser.parse_args()

    calls = [0]
    real_call = RemoteEnv._call

    def counted(self, *a, **kw):  # type: ignore[no-untyped-def]
        calls[0] += 1
        return real_call(self, *a, **kw)

    RemoteEnv._call = counted  # type: ignore[method-assign]
    ok = True
    with tempfile.TemporaryDirectory() as tmp, ServerProcess("serve-env", "tabletop") as server:
        print(f"serve-env tabletop at {server.url}; tasks {args.tasks} x {args.runs} runs, --jobs 1")
        print(f"{'pipeline':<10} {'episodes':>8} {'local s/ep':>10} {'remote s/ep':>11} {'calls/ep':>8} "
              f"{'overhead ms/call':>16} {'remote/local':>12} {'records equal':>13}")
        for pipeline in ("none", "lera"):
            timings = {}
            outcomes = {}
            for env, options in (("tabletop", {}), ("remote", {"url": server.url})):
                before = calls[0]
                outcome = execute_run(RunSpec(
                    jobs=1, env=env, env_options=options, pipelines=[pipeline], models=["reference"], tasks=args.tasks,
                    runs=args.runs, out=str(Path(tmp) / f"{pipeline}-{env}"), progress=False,
                    router={"cache_mode": "off"}))
                timings[env] = outcome.episodes_s
                outcomes[env] = (outcome, calls[0] - before)
            episodes = len(outcomes["tabletop"][0].records)
            made = outcomes["remote"][1]
            same = comparable(outcomes["tabletop"][0].records) == comparable(outcomes["remote"][0].records)
            ok = ok and same
            overhead_ms = (timings["remote"] - timings["tabletop"]) / made * 1000
            print(f"{pipeline:<10} {episodes:>8} {timings['tabletop'] / episodes:>10.4f} "
                  f"{timings['remote'] / episodes:>11.4f} {made / episodes:>8.1f} {overhead_ms:>16.2f} "
                  f"{timings['remote'] / timings['tabletop']:>11.2f}x {str(same):>13}", flush=True)
        code = server.stop()
    print(f"server exit code {code}")
    return 0 if ok and code == 0 else 1


if __name__ == "__main__":
    raise SystemExit(main())
