"""run_episode: pure, picklable, deterministic; hints only for the reference provider."""

from __future__ import annotations

import pickle

import pytest

from lera_flow.agent import episode as episode_module
from lera_flow.agent.options import AgentOptions
from lera_flow.agent.episode import EpisodeSettings, register_env, run_episode
from lera_flow.pipeline.result import ReplanInputs, ReplanResult

from tests.agent.fake_env import FakeEnv
from tests.evaluation.independent import strip_timing


def test_settings_and_records_pickle_and_repeat_exactly() -> None:
    register_env("fake", {}, FakeEnv())
    settings = EpisodeSettings(env="fake", task=3, run=4, pipeline="none")
    assert pickle.loads(pickle.dumps(settings)) == settings
    a, b = run_episode(settings), run_episode(settings)
    assert pickle.loads(pickle.dumps(a)) == a
    assert strip_timing(a.model_dump(mode="json")) == strip_timing(b.model_dump(mode="json"))
    assert a.seed == 304 and a.key == ("none", "reference", 3, 4)


def test_failure_category_follows_the_outcome() -> None:
    register_env("fake", {}, FakeEnv(drops={(1, 0): {0}}))
    oracle = run_episode(EpisodeSettings(env="fake", task=1, run=0, pipeline="none"))
    assert not oracle.success and oracle.failure == "goal_not_reached"
    assert oracle.end_reason == "plan_exhausted" and oracle.goals_satisfied == 0


def test_checker_flips_come_from_the_agent_stream() -> None:
    register_env("fake", {}, FakeEnv(drops={}))
    flipped = [run_episode(EpisodeSettings(env="fake", task=3, run=r, pipeline="none", agent=AgentOptions(checker_flip_p=0.3)))
               for r in range(8)]
    steps = [s for rec in flipped for s in rec.steps]
    assert any(s.checker_success != s.true_success for s in steps)
    again = run_episode(EpisodeSettings(env="fake", task=3, run=0, pipeline="none", agent=AgentOptions(checker_flip_p=0.3)))
    assert [s.checker_success for s in again.steps] == [s.checker_success for s in flipped[0].steps]


class Spy:
    def __init__(self) -> None:
        self.inputs: list[ReplanInputs] = []


@pytest.mark.parametrize(("model", "gets_hints"), [("reference", True), ("scripted/replies", False),
                                                    ("openai/gpt-4o", False)])
def test_hints_reach_only_the_reference_provider(monkeypatch, model: str, gets_hints: bool) -> None:
    register_env("fake", {}, env := FakeEnv(drops={(1, 0): {0}}))
    seen: list[ReplanInputs] = []
    monkeypatch.setattr(episode_module, "get_router", lambda settings: object())

    def fake_run_pipeline(pipeline, inputs, router, **options):  # type: ignore[no-untyped-def]
        seen.append(inputs)
        return ReplanResult(pipeline=pipeline.name, plan=env.correct_plan())

    import lera_flow.pipeline.runner as runner

    monkeypatch.setattr(runner, "run_pipeline", fake_run_pipeline)
    record = run_episode(EpisodeSettings(env="fake", task=1, run=0, pipeline="lera", model=model))
    assert record.success and len(seen) == 1
    assert (seen[0].hints is not None) is gets_hints
    assert seen[0].image is not None  # lera's Look stage takes the frame


def test_real_tabletop_episode_with_reference_is_deterministic(tmp_path) -> None:
    for run in range(10):  # the first run of task 8 whose drops force a replan
        settings = EpisodeSettings(env="tabletop", task=8, run=run, pipeline="lera", model="reference",
                                   frames_dir=str(tmp_path))
        a = run_episode(settings)
        if a.replans:
            break
    b = run_episode(settings)
    assert a.success and a.replans
    assert strip_timing(a.model_dump(mode="json")) == strip_timing(b.model_dump(mode="json"))
    for rep in a.replans:
        assert (tmp_path / f"{rep.frame_sha256}.png").is_file()
        assert [s.stage for s in rep.result.stages] == ["look", "explain", "replan"]
        assert rep.old_plan[0] == rep.failed_action
