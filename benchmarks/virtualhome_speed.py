"""Speed of the VirtualHome-ChaOS environment: every episode with ``--pipeline none``.

Runs all episodes of the shipped dataset through ``lera_flow.agent``'s
``run_episode`` (the Oracle agent: failed steps skipped) on a process pool and
prints wall time, episodes per second and the Oracle SR. Target (issue 7): all
>= 500 episodes in under 30 s on 2 cores.

    python benchmarks/virtualhome_speed.py [--jobs 2] [--pipeline none] [--limit N]
"""

from __future__ import annotations

import argparse
import resource
import sys
import time

from lera_flow.agent.episode import EpisodeSettings
from lera_flow.agent.records import EpisodeRecord
from lera_flow.envs.virtualhome.dataset import load_dataset
from lera_flow.evaluation.pool import run_episodes

TARGET_S = 30.0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--pipeline", default="none", help="none (Oracle) or e.g. lera")
    parser.add_argument("--model", default="reference")
    parser.add_argument("--limit", type=int, default=None, help="only the first N episodes")
    args = parser.parse_args(argv)
    episodes = load_dataset().episodes[: args.limit]
    overrides = () if args.pipeline == "none" else ("action_schema=virtualhome",)
    settings = [
        EpisodeSettings(env="virtualhome", task=e.episode_id, run=0, pipeline=args.pipeline,
                        model=args.model, overrides=overrides)
        for e in episodes
    ]
    records: list[EpisodeRecord] = []
    started = time.perf_counter()
    run_episodes(settings, jobs=args.jobs, on_record=records.append)
    wall = time.perf_counter() - started
    cpu = sum(
        usage.ru_utime + usage.ru_stime
        for usage in (resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN))
    )
    sr = 100.0 * sum(r.success for r in records) / len(records)
    unchanged = 100.0 * sum(e.variant == "original" for e in episodes) / len(episodes)
    print(f"virtualhome {args.pipeline}/{args.model}: {len(records)} episodes, jobs={args.jobs}, "
          f"{wall:.2f} s wall (process start-up included), {len(records) / wall:.1f} episodes/s; "
          f"{cpu:.2f} s CPU in all processes (less sensitive to other load on the machine)")
    print(f"SR {sr:.2f} % (share of unchanged episodes: {unchanged:.2f} %)")
    if args.pipeline == "none" and args.limit is None:
        verdict = "meets" if wall < TARGET_S else "MISSES"
        print(f"{verdict} the target: all episodes in under {TARGET_S:.0f} s")
        return 0 if wall < TARGET_S else 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
