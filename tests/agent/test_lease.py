"""Episodes interleaved on one shared environment give exactly the records of a sequential run."""

from __future__ import annotations

import threading

from lera_flow.agent.checker import Checker
from lera_flow.agent.lease import SharedEnvironment
from lera_flow.agent.loop import Agent
from lera_flow.pipeline.result import ReplanInputs, ReplanResult
from tests.agent.fake_env import FakeEnv

SCENARIOS = [(task, run) for task in (1, 2, 3) for run in range(4)]


def correct_replanner(env_of):  # type: ignore[no-untyped-def]
    def replan(inputs: ReplanInputs) -> ReplanResult:
        return ReplanResult(pipeline="good", plan=env_of().correct_plan())
    return replan


DROPS = {scenario: {0} for scenario in SCENARIOS}
"""Every scenario drops on its first place, so every episode replans at least once."""


def sequential() -> dict:
    env = FakeEnv(drops=DROPS)
    out = {}
    for task, run in SCENARIOS:
        agent = Agent(env, replanner=correct_replanner(lambda: env), checker=Checker(0.1, task=task, run=run))
        result = agent.run(task, run)
        out[(task, run)] = ([s.model_dump() for s in result.steps], result.goals, result.end_reason)
    return out


def interleaved(shared: SharedEnvironment) -> dict:
    """Every scenario's episode on its own thread, all of them mid-way at once."""
    results: dict = {}
    barrier = threading.Barrier(len(SCENARIOS))

    def episode(task: int, run: int) -> None:
        lease = shared.lease()

        def replan(inputs: ReplanInputs) -> ReplanResult:
            barrier.wait(timeout=10) if not replan.waited else None  # every episode is mid-way at once
            replan.waited = True
            plan = lease.reference_hints(inputs.failed_action, inputs.remaining_plan)  # positions the env
            del plan
            return ReplanResult(pipeline="good", plan=lease.correct_plan())

        replan.waited = False
        agent = Agent(lease, replanner=replan, checker=Checker(0.1, task=task, run=run))
        try:
            result = agent.run(task, run)
        finally:
            lease.finish()
        results[(task, run)] = ([s.model_dump() for s in result.steps], result.goals, result.end_reason)

    threads = [threading.Thread(target=episode, args=s) for s in SCENARIOS]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=30)
    return results


def test_interleaved_episodes_replay_to_the_same_records() -> None:
    shared = SharedEnvironment(FakeEnv(drops=DROPS))
    assert interleaved(shared) == sequential()
    assert shared.replays > 0  # the environment really was taken back and replayed


def test_a_pool_as_large_as_the_episodes_in_flight_never_replays() -> None:
    built: list[FakeEnv] = []

    def spawn() -> FakeEnv:
        built.append(FakeEnv(drops=DROPS))
        return built[-1]

    shared = SharedEnvironment(FakeEnv(drops=DROPS), spawn=spawn, size=len(SCENARIOS))
    assert interleaved(shared) == sequential()
    assert shared.replays == 0
    assert len(built) == len(SCENARIOS) - 1  # one environment per episode in flight


def test_a_small_pool_shares_and_replays_to_the_same_records() -> None:
    built: list[FakeEnv] = []

    def spawn() -> FakeEnv:
        built.append(FakeEnv(drops=DROPS))
        return built[-1]

    shared = SharedEnvironment(FakeEnv(drops=DROPS), spawn=spawn, size=3)
    assert interleaved(shared) == sequential()
    assert len(built) == 2  # never more than the pool's size
    assert shared.replays > 0


def test_a_finished_episode_frees_its_environment_for_the_next() -> None:
    shared = SharedEnvironment(FakeEnv(drops=DROPS), spawn=lambda: FakeEnv(drops=DROPS), size=4)
    for task, run in SCENARIOS[:3]:
        lease = shared.lease()
        lease.reset(task, run)
        lease.finish()
    assert len(shared.simulators) == 1
