"""A tabletop scenario's episode is the same whatever ran before it in the process.

Issue 21: with the friction grasp and the official frame noise, a recording made
with ``--jobs 2`` missed in a replay with ``--jobs 1``. The cause was the frame
noise: it came from one stream per scenario, positioned by the frames taken so
far, and a lease that takes its environment back after another episode used it
resets the scenario and replays the actions, not the frames, so the episode's
next frame got the noise of an earlier one. Here each scenario runs fresh (its
own environment), after other scenarios in one environment (both orders) and
interleaved with them on one shared environment; every record must be the same.
"""

from __future__ import annotations

import re
import threading

from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.agent.checker import Checker
from lera_flow.agent.lease import SharedEnvironment
from lera_flow.agent.loop import Agent
from lera_flow.envs.base import Environment
from lera_flow.envs.tabletop import TabletopEnv
from lera_flow.pipeline.result import ReplanInputs, ReplanResult

SCENARIOS = [(1, 0), (4, 1), (8, 0), (10, 1)]
"""Each drops at least once under the defaults (friction grasp, official scene and noise)."""
_CALL = re.compile(r"^(\w+)\((?:'([^']*)')?\)$")


def _action(text: str) -> Action:
    m = _CALL.match(text)
    assert m, text
    return Action.of(m.group(1), *([m.group(2)] if m.group(2) else []))


def _reference(inputs: ReplanInputs) -> ReplanResult:
    hints = inputs.privileged.hints()
    return ReplanResult(pipeline="reference", plan=Plan.of([_action(t) for t in hints.plan]))


def _episode(env: Environment, task: int, run: int, replan=_reference) -> dict:  # type: ignore[no-untyped-def]
    agent = Agent(env, replanner=replan, checker=Checker(0.0, task=task, run=run), uses_image=True,
                  save_frames=True, max_replans=3)
    result = agent.run(task, run)
    return {
        "steps": [s.model_dump() for s in result.steps],
        "replans": len(result.replans),
        "first_frame": result.initial_frame_sha256,
        "goals": result.goals,
        "end": result.end_reason,
    }


def _fresh() -> dict:
    out = {}
    for scenario in SCENARIOS:
        env = TabletopEnv()
        try:
            out[scenario] = _episode(env, *scenario)
        finally:
            env.close()
    return out


def test_a_scenario_after_others_in_one_environment_gives_the_fresh_record() -> None:
    fresh = _fresh()
    assert all(record["replans"] for record in fresh.values())  # every scenario dropped and replanned
    env = TabletopEnv()
    try:
        assert {s: _episode(env, *s) for s in SCENARIOS} == fresh
        assert {s: _episode(env, *s) for s in reversed(SCENARIOS)} == fresh
    finally:
        env.close()


def test_episodes_interleaved_on_one_shared_environment_give_the_fresh_records() -> None:
    shared = SharedEnvironment(TabletopEnv())
    results: dict = {}
    barrier = threading.Barrier(len(SCENARIOS))

    def episode(task: int, run: int) -> None:
        lease = shared.lease()
        waited = []

        def replan(inputs: ReplanInputs) -> ReplanResult:
            if not waited:  # every episode is mid-way at once: the others use the environment now
                waited.append(barrier.wait(timeout=120))
            return _reference(inputs)

        try:
            results[(task, run)] = _episode(lease, task, run, replan)  # type: ignore[arg-type]
        finally:
            lease.finish()

    threads = [threading.Thread(target=episode, args=s) for s in SCENARIOS]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=600)
    try:
        assert shared.replays > 0  # the environment really was lent and replayed
        assert results == _fresh()
    finally:
        shared.close()
