"""Summary labels: pinned stage models are shown, episode time is per episode (mean and p95)."""

from __future__ import annotations

from lera_flow.evaluation.summary import agent_label, percentile, pipeline_names, summarize
from lera_flow.evaluation.writers import render_markdown
from tests.evaluation import fake_world


def test_a_pinned_stage_model_is_named_in_the_model_column(tmp_path, monkeypatch) -> None:
    from lera_flow.evaluation.harness import execute_run

    fake_world.install(monkeypatch)
    outcome = execute_run(fake_world.spec(tmp_path / "r", pipelines=["good"], runs=2))
    records = [r.model_copy(update={"replans": tuple(
        rep.model_copy(update={"result": rep.result.model_copy(update={"stages": tuple(
            s.model_copy(update={"model": "openai/gpt-4o-mini"}) if s.stage == "look" else s
            for s in rep.result.stages)})}) for rep in r.replans)}) for r in outcome.records]
    summary = summarize(records, pipelines=["good"], models=["reference"], expected_episodes=len(records))
    assert summary.rows[0].model_label == "reference (privileged, not a VLM) (look: openai/gpt-4o-mini)"
    plain = summarize(outcome.records, pipelines=["good"], models=["reference"],
                      expected_episodes=len(records))
    assert "(" not in plain.rows[0].model_label.replace("(privileged, not a VLM)", "")


def test_episode_time_is_per_episode(tmp_path, monkeypatch) -> None:
    from lera_flow.evaluation.harness import execute_run

    fake_world.install(monkeypatch)
    outcome = execute_run(fake_world.spec(tmp_path / "r", pipelines=["none"], runs=5))
    times = [1.0, 2.0, 3.0, 4.0, 100.0] * 3
    records = [r.model_copy(update={"wall_time_s": t}) for r, t in zip(outcome.records, times)]
    usage = summarize(records, pipelines=["none"], models=["reference"], expected_episodes=15).rows[0].usage
    assert usage.episode_time_mean_s == sum(times) / len(times)
    assert usage.episode_time_p95_s == 100.0 and percentile([1.0, 2.0, 3.0, 4.0], 50) == 2.0
    assert "Episode time, mean / p95 (s)" in render_markdown(
        summarize(records, pipelines=["none"], models=["reference"], expected_episodes=15))


def test_agent_labels_name_the_oracle_and_pipeline_files_without_their_folders() -> None:
    assert agent_label("none") == "Oracle (no replanning)"
    assert agent_label("lera") == "lera"
    assert agent_label("docs/examples/my-lab/pipelines/look-check-replan.yaml") == "look-check-replan.yaml"
    assert agent_label("C:\\lab\\critic.yml") == "critic.yml"


def test_a_pipeline_given_as_a_path_is_labelled_by_the_name_in_its_file() -> None:
    resolved = {"my/pipelines/critic.yaml @ openai/gpt-4o": {"name": "critic"},
                "lera @ openai/gpt-4o": {"name": "lera"}}
    names = pipeline_names(resolved)
    assert names == {"my/pipelines/critic.yaml": "critic", "lera": "lera"}
    assert agent_label("my/pipelines/critic.yaml", names) == "critic"
    assert agent_label("none", names) == "Oracle (no replanning)"


def test_replans_without_an_answer_are_counted_per_kind_and_said_in_words(tmp_path, monkeypatch) -> None:
    from lera_flow.evaluation.causes import no_answer_sentence
    from lera_flow.evaluation.harness import execute_run
    from lera_flow.pipeline.result import ReplanFailure

    fake_world.install(monkeypatch)
    outcome = execute_run(fake_world.spec(tmp_path / "r", pipelines=["good"], runs=3))
    kinds = iter(["refusal", "refusal", "blocked"] * 10)
    records, expected = [], {"refusal": 0, "blocked": 0}
    for record in outcome.records:
        if record.replans:
            kind = next(kinds)
            expected[kind] += 1
            failed = record.replans[0].model_copy(update={"new_plan": None, "result": record.replans[0].result.model_copy(
                update={"plan": None, "failure": ReplanFailure(kind=kind, message="no", error="NoAnswer")})})
            record = record.model_copy(update={"replans": (failed,), "failure": kind, "end_reason": kind})
        records.append(record)
    assert expected["blocked"] >= 1
    row = summarize(records, pipelines=["good"], models=["reference"], expected_episodes=len(records)).rows[0]
    assert row.no_answers == {k: n for k, n in expected.items() if n}
    assert row.failures["refusal"] == expected["refusal"]
    sentence = no_answer_sentence(row.no_answers)
    assert sentence.startswith(f"{expected['refusal']} replans refused by the model")
    assert sentence.endswith(f"{expected['blocked']} replan{'s' if expected['blocked'] > 1 else ''} blocked by the provider")
    assert sentence in render_markdown(summarize(records, pipelines=["good"], models=["reference"],
                                                 expected_episodes=len(records)))
