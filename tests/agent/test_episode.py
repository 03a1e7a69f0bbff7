"""run_episode through the Runtime: deterministic records; the privileged context is always passed,
opaque, and read only by the reference provider."""

from __future__ import annotations

import pickle

import pytest

from lera_flow.agent.options import AgentOptions
from lera_flow.pipeline.result import ReplanInputs, ReplanResult

from tests.agent.fake_env import FakeEnv
from tests.agent.runs import episode
from tests.evaluation.independent import strip_timing


def test_records_pickle_and_repeat_exactly() -> None:
    env = FakeEnv()
    a, b = episode(env, 3, 4), episode(env, 3, 4)
    assert pickle.loads(pickle.dumps(a)) == a
    assert strip_timing(a.model_dump(mode="json")) == strip_timing(b.model_dump(mode="json"))
    assert a.seed == 304 and a.key == ("none", "reference", 3, 4)


def test_failure_category_follows_the_outcome() -> None:
    oracle = episode(FakeEnv(drops={(1, 0): {0}}), 1, 0, agent=AgentOptions(oracle_policy="skip"))
    assert not oracle.success and oracle.failure == "goal_not_reached"
    assert oracle.end_reason == "plan_exhausted" and oracle.goals_satisfied == 0
    stopped = episode(FakeEnv(drops={(1, 0): {0}}), 1, 0, agent=AgentOptions(oracle_policy="stop"))
    assert stopped.end_reason == "oracle_stopped" and stopped.failure == "goal_not_reached"
    assert len(stopped.steps) < len(oracle.steps)


def test_checker_flips_come_from_the_agent_stream() -> None:
    env = FakeEnv(drops={})
    flipped = [episode(env, 3, r, agent=AgentOptions(checker_flip_p=0.3)) for r in range(8)]
    steps = [s for rec in flipped for s in rec.steps]
    assert any(s.checker_success != s.true_success for s in steps)
    again = episode(env, 3, 0, agent=AgentOptions(checker_flip_p=0.3))
    assert [s.checker_success for s in again.steps] == [s.checker_success for s in flipped[0].steps]


@pytest.mark.parametrize(("model", "reads_it"), [("reference", True), ("openai/gpt-4o", False)])
def test_the_privileged_context_is_always_passed_and_only_reference_reads_it(
    monkeypatch, model: str, reads_it: bool
) -> None:
    env = FakeEnv(drops={(1, 0): {0}})
    seen: list[ReplanInputs] = []
    import lera_flow.pipeline.runner as runner

    def fake_run_pipeline(pipeline, inputs, router, **options):  # type: ignore[no-untyped-def]
        seen.append(inputs)
        if model == "reference":
            inputs.privileged.hints()  # what the reference provider does
        return ReplanResult(pipeline=pipeline.name, plan=env.correct_plan())

    monkeypatch.setattr(runner, "run_pipeline", fake_run_pipeline)
    monkeypatch.setenv("OPENAI_API_KEY", "sk-not-used-by-this-test")
    record = episode(env, 1, 0, pipeline="lera", model=model)
    assert record.success and len(seen) == 1
    assert seen[0].privileged is not None  # always there, opaque
    assert (env.hint_calls > 0) is reads_it  # computed only when a privileged provider asks
    assert seen[0].image is not None  # lera's Look stage takes the frame


def test_real_tabletop_episode_with_reference_is_deterministic(tmp_path) -> None:
    for run in range(10):  # the first run of task 8 whose drops force a replan
        a = episode("tabletop", 8, run, pipeline="lera", frames_dir=str(tmp_path))
        if a.replans:
            break
    b = episode("tabletop", 8, run, pipeline="lera", frames_dir=str(tmp_path))
    assert a.success and a.replans
    assert strip_timing(a.model_dump(mode="json")) == strip_timing(b.model_dump(mode="json"))
    for rep in a.replans:
        assert (tmp_path / f"{rep.frame_sha256}.png").is_file()
        assert [s.stage for s in rep.result.stages] == ["look", "explain", "replan"]
        assert rep.old_plan[0] == rep.failed_action
