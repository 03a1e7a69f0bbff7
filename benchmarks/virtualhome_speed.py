"""Speed of the VirtualHome environments: every episode of a suite through the agent.

Runs all episodes of ``--suite chaos`` (the generated VirtualHome-ChaOS
episodes), ``--suite eai`` (eai-eval's real tasks and their ChaOS variants) or
both (the default) through ``execute_run`` (the local executor, as ``lera-flow
run`` does), and prints wall time, episodes per second and the Oracle SR beside the
share of unchanged episodes. Target (issues 7 and 11): each whole suite with
``--pipeline none`` in under 30 s on 2 cores.

    python benchmarks/virtualhome_speed.py [--suite chaos|eai|both] [--jobs 2] [--pipeline none] [--limit N]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

from lera_flow.evaluation.harness import execute_run
from lera_flow.evaluation.run_spec import RunSpec

TARGET_S = 30.0


def suite_tasks(suite: str) -> list[tuple[int, bool]]:
    """(task id, unchanged?) for every episode of ``suite``, read from the task data alone."""
    if suite == "chaos":
        from lera_flow.envs.virtualhome.chaos_dataset import load_dataset

        return [(e.episode_id, e.variant == "original") for e in load_dataset().episodes]
    from lera_flow.envs.virtualhome.eai_tasks import EaiSource

    return [(t.task_id, t.info["variant"] == "original") for t in EaiSource().tasks()]


def bench(suite: str, *, jobs: int, pipeline: str, model: str, limit: int | None) -> bool:
    """Run one suite and print its line; True if it meets the target (or no target applies)."""
    tasks = suite_tasks(suite)[:limit]
    with tempfile.TemporaryDirectory() as tmp:
        spec = RunSpec(env="virtualhome", env_options={"suite": suite}, pipelines=[pipeline], models=[model],
                       tasks=",".join(str(task) for task, _ in tasks), runs=1, jobs=jobs,
                       out=str(Path(tmp) / "run"), progress=False, router={"cache_mode": "off"})
        started = time.perf_counter()
        records = execute_run(spec).records
        wall = time.perf_counter() - started
    sr = 100.0 * sum(r.success for r in records) / len(records)
    unchanged = 100.0 * sum(original for _, original in tasks) / len(tasks)
    print(f"virtualhome suite={suite} {pipeline}/{model}: {len(records)} episodes, jobs={jobs}, "
          f"{wall:.2f} s wall (start-up and writing the run directory included), "
          f"{len(records) / wall:.1f} episodes/s")
    print(f"  SR {sr:.2f} % over episodes (share of unchanged episodes: {unchanged:.2f} %)")
    if pipeline == "none" and limit is None:
        print(f"  {'meets' if wall < TARGET_S else 'MISSES'} the target: the whole suite in under {TARGET_S:.0f} s")
        return wall < TARGET_S
    return True


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--suite", choices=("chaos", "eai", "both"), default="both")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--pipeline", default="none", help="none (Oracle) or e.g. lera")
    parser.add_argument("--model", default="reference")
    parser.add_argument("--limit", type=int, default=None, help="only the first N episodes of each suite")
    args = parser.parse_args(argv)
    suites = ("chaos", "eai") if args.suite == "both" else (args.suite,)
    met = [bench(s, jobs=args.jobs, pipeline=args.pipeline, model=args.model, limit=args.limit) for s in suites]
    return 0 if all(met) else 1


if __name__ == "__main__":
    sys.exit(main())
