"""Speed of the tabletop environment: the 100 scenarios without and with replanning.

Runs the 100 no-replan (Oracle: stops at the first reported failure) scenarios
in a process pool, then the 100 scenarios with ``lera`` + ``reference`` through
``lera_flow.agent`` (a frame rendered per replan). If the agent package cannot
run, a stand-in loop replaces the plan by the environment's reference hints and
renders one frame per replan. Prints wall time, scenarios/s, the time of a
4-action episode, SR/GCR and how many drops left the block unpickable where it
landed; ``--profile`` prints where one process spends its time.

    python benchmarks/tabletop_speed.py [--jobs 2] [--profile] [--save-frames docs/frames] [--env-opt grasp=assisted]
"""

from __future__ import annotations

import argparse
import cProfile
import multiprocessing
import os
import pstats
import re
import sys
import time
from pathlib import Path

from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.envs.tabletop import TASKS, TabletopEnv

SCENARIOS = [(task.task_id, run) for task in TASKS for run in range(10)]
MAX_REPLANS = 5
_ENV: TabletopEnv | None = None
ENV_OPTIONS: dict[str, str] = {}
"""``--env-opt KEY=VALUE`` settings, set before the worker processes fork."""
_CALL = re.compile(r"^(\w+)\((?:'([^']*)')?\)$")


def _env() -> TabletopEnv:
    global _ENV
    if _ENV is None:
        _ENV = TabletopEnv(**ENV_OPTIONS)  # type: ignore[arg-type]
    return _ENV


Result = tuple[int, int, bool, float, float, list[str]]
"""(task, run, success, GCR, seconds, why each drop's block could not be picked, "" if it could)."""


def _drops(env: TabletopEnv) -> list[str]:
    return [d.pick_problem for d in env.drop_log]


def oracle_episode(scenario: tuple[int, int]) -> Result:
    """The ground-truth plan up to the first reported failure (the official Oracle)."""
    started = time.perf_counter()
    env = _env()
    task = env.reset(*scenario)
    for action in task.plan:
        if not env.execute(action).detected:
            break
    status = [g.satisfied for g in env.goal_status()]
    return (*scenario, all(status), sum(status) / len(status), time.perf_counter() - started, _drops(env))


def _parse(text: str) -> Action:
    match = _CALL.match(text)
    assert match, text
    return Action.of(match.group(1), *([match.group(2)] if match.group(2) else []))


def hints_episode(scenario: tuple[int, int]) -> Result:
    """Stand-in replanner: on failure render a frame and take the reference hints' plan."""
    started = time.perf_counter()
    env = _env()
    task = env.reset(*scenario)
    plan, i, replans = list(task.plan), 0, 0
    while i < len(plan):
        outcome = env.execute(plan[i])
        if outcome.detected:
            if plan[i].name == "done":
                break
            i += 1
            continue
        if replans == MAX_REPLANS:
            break
        replans += 1
        env.observe(image=True)
        hints = env.reference_hints(plan[i], Plan.of(plan[i:]))
        plan, i = [_parse(t) for t in hints.plan], 0
    status = [g.satisfied for g in env.goal_status()]
    return (*scenario, all(status), sum(status) / len(status), time.perf_counter() - started, _drops(env))


_RUNTIMES: dict[int, object] = {}
"""This benchmark's own per-process cache (the library itself keeps none)."""


def agent_episode(scenario: tuple[int, int]) -> Result:
    """The real agent loop: ``lera`` pipeline, ``reference`` model, no cache."""
    from lera_flow.evaluation.run_spec import RunSpec
    from lera_flow.evaluation.runtime import Runtime

    runtime = _RUNTIMES.get(os.getpid())
    if runtime is None:
        spec = RunSpec(env="tabletop", pipelines=["lera"], models=["reference"], jobs=1, progress=False,
                       router={"cache_mode": "off"}, env_options=dict(ENV_OPTIONS))
        runtime = _RUNTIMES[os.getpid()] = Runtime(spec)
    started = time.perf_counter()
    record = runtime.run(("lera", "reference", *scenario))  # type: ignore[attr-defined]
    gcr = record.goals_satisfied / max(record.goals_total, 1)
    env = runtime.environment.env  # type: ignore[attr-defined]  # the episode's environment, this process
    return (*scenario, record.success, gcr, time.perf_counter() - started, _drops(env))  # type: ignore[arg-type]


def agent_available() -> str:
    """Empty when ``lera_flow.agent`` can run a lera+reference episode here; else why not."""
    try:
        agent_episode((1, 0))
    except Exception as exc:  # noqa: BLE001 - any failure means "use the stand-in"
        return f"{type(exc).__name__}: {exc}"
    return ""


def _cpu(_: int) -> float:
    """CPU seconds this worker has used (user + system)."""
    return time.process_time()


def run_pool(fn, jobs: int) -> tuple[list, float, float]:
    """Results, wall seconds (pool start included) and CPU seconds of the workers."""
    started = time.perf_counter()
    with multiprocessing.get_context("fork").Pool(jobs) as pool:
        results = pool.map(fn, SCENARIOS, chunksize=5)
        wall = time.perf_counter() - started
        cpu = sum(pool.map(_cpu, range(jobs), chunksize=1))  # one call per worker, usually
    return results, wall, cpu


def report(label: str, results: list, wall: float, cpu: float) -> None:
    n = len(results)
    sr = sum(r[2] for r in results) / n
    gcr = sum(r[3] for r in results) / n
    four = sorted(r[4] for r in results if r[0] == 1)
    drops = [why for r in results for why in r[5]]
    stuck = [why for why in drops if why]
    lost = [f"task {r[0]} run {r[1]}" for r in results if not r[2]]
    print(
        f"{label}: {n} scenarios in {wall:.2f} s wall = {n / wall:.1f} scenarios/s "
        f"(CPU {cpu:.2f} s in workers, load average {os.getloadavg()[0]:.1f}); "
        f"SR {100 * sr:.2f}  GCR {100 * gcr:.2f}; "
        f"4-action episode (task 1, median) {1000 * four[len(four) // 2]:.0f} ms; "
        f"mean episode {1000 * sum(r[4] for r in results) / n:.0f} ms (incl. scene builds)"
    )
    share = f"{100 * len(stuck) / len(drops):.1f}%" if drops else "-"
    print(f"  drops: {len(drops)}, left the block unpickable where it landed: {len(stuck)} ({share})"
          + "".join(f"\n    {why}" for why in stuck))
    if label.startswith("lera"):
        print(f"  episodes lost: {', '.join(lost) or 'none'}")


def profile(fn, scenarios: list[tuple[int, int]]) -> None:
    profiler = cProfile.Profile()
    profiler.enable()
    for scenario in scenarios:
        fn(scenario)
    profiler.disable()
    stats = pstats.Stats(profiler, stream=sys.stdout)
    stats.sort_stats("tottime").print_stats(12)


def save_frames(directory: Path) -> None:
    """Start, right after a drop (what a model sees at the replan), and the end after replanning."""
    directory.mkdir(parents=True, exist_ok=True)
    env = TabletopEnv()
    task = env.reset(8, 0)
    (directory / "tabletop_start.png").write_bytes(env.render().png)
    plan, i, replans, dropped = list(task.plan), 0, 0, False
    while i < len(plan) and replans <= MAX_REPLANS:
        outcome = env.execute(plan[i])
        if outcome.detected:
            if plan[i].name == "done":
                break
            i += 1
            continue
        if not dropped and outcome.fault == "drop":
            (directory / "tabletop_after_drop.png").write_bytes(env.render().png)
            dropped = True
        replans += 1
        plan, i = [_parse(t) for t in env.reference_hints(plan[i], Plan.of(plan[i:])).plan], 0
    (directory / "tabletop_end.png").write_bytes(env.render().png)
    print(f"frames: task 8 run 0, {replans} replans, goals {[g.satisfied for g in env.goal_status()]} -> {directory}")
    env.close()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--profile", action="store_true", help="cProfile 20 scenarios in this process")
    parser.add_argument("--save-frames", type=Path, default=None, metavar="DIR")
    parser.add_argument("--skip-replan", action="store_true")
    parser.add_argument(
        "--stand-in", action="store_true", help="also time the hints-driven stand-in (environment cost alone)"
    )
    parser.add_argument("--env-opt", action="append", default=[], metavar="KEY=VALUE",
                        help="a tabletop option, as lera-flow run takes it (repeatable)")
    args = parser.parse_args()
    ENV_OPTIONS.update(item.split("=", 1) for item in args.env_opt)
    if args.save_frames:
        save_frames(args.save_frames)
        return 0
    results, wall, cpu = run_pool(oracle_episode, args.jobs)
    report(f"no-replan (Oracle), {args.jobs} processes", results, wall, cpu)
    if not args.skip_replan:
        why = agent_available()
        if why or args.stand_in:
            if why:
                print(f"lera_flow.agent unavailable ({why}); stand-in: hints-driven replanning, a frame per replan")
            results, wall, cpu = run_pool(hints_episode, args.jobs)
            report(f"replanning stand-in (reference hints), {args.jobs} processes", results, wall, cpu)
        if not why:
            results, wall, cpu = run_pool(agent_episode, args.jobs)
            report(f"lera + reference via lera_flow.agent, {args.jobs} processes", results, wall, cpu)
    if args.profile:
        print("\nprofile: 20 no-replan scenarios (tasks 1-10, runs 0-1), one process")
        profile(oracle_episode, [(t, r) for t in range(1, 11) for r in range(2)])
        print("\nprofile: the same 20 with hints-driven replanning and a frame per replan")
        profile(hints_episode, [(t, r) for t in range(1, 11) for r in range(2)])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
