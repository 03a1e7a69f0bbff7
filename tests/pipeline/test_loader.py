"""Pipelines load into validated graphs; overrides and models resolve as documented."""

from __future__ import annotations

from pathlib import Path

import pytest

from lera_flow.errors import PipelineError, TemplateError, UsageError
from lera_flow.pipeline.loader import load_pipeline

SHIPPED = {
    "lera": (["look", "explain", "replan"], True),
    "lra": (["look", "replan"], True),
    "era": (["look", "explain", "replan"], False),  # the official ERa: Look without the image
    "ra": (["replan"], False),
    "baseline": (["replan"], True),
    "lera-4frames": (["look", "explain", "replan"], True),
    "lera-plus": (["look", "explain", "replan"], True),
    "lra-plus": (["look", "replan"], True),
    "era-plus": (["explain", "replan"], False),
    "ra-plus": (["replan"], False),
    "baseline-plus": (["replan"], True),
    "ra-vote": (["replan"], False),
    "lera-vote": (["look", "explain", "replan"], True),
    "lera-two-looks": (["look", "look_plus", "explain", "replan"], True),
}


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_every_shipped_pipeline_loads_in_paper_order(name: str) -> None:
    order, sees_image = SHIPPED[name]
    pipeline = load_pipeline(name)
    assert pipeline.name == name
    assert [s.id for s in pipeline.stages] == order
    assert pipeline.uses_image is sees_image
    assert pipeline.spec.action_schema == "tabletop"
    final = pipeline.stages[-1]
    assert pipeline.output_stage == final.id and final.spec.output == "plan"


@pytest.mark.parametrize("name", ["lera", "lera-4frames", "lera-plus"])
def test_only_look_sees_the_image_in_lera(name: str) -> None:
    for stage in load_pipeline(name).stages:
        wired = set(stage.node.inputs.values())
        assert bool(wired & {"input.image", "input.images"}) is (stage.id == "look"), stage.id


def test_the_4_frame_variant_asks_for_the_last_four_frames() -> None:
    pipeline = load_pipeline("lera-4frames")
    assert (pipeline.spec.frames.count, pipeline.spec.frames.stride) == (4, 1)
    assert pipeline.uses_frame_history and not load_pipeline("lera").uses_frame_history
    assert load_pipeline("lera").spec.frames.count == 1


def test_baseline_is_one_replan_style_call_with_the_image() -> None:
    (stage,) = load_pipeline("baseline").stages
    assert stage.spec.name == "replan_with_image"
    assert stage.node.inputs["image"] == "input.image"
    assert stage.spec.output == "plan"


def test_era_looks_without_an_image_and_replan_reads_look() -> None:
    stages = {s.id: s for s in load_pipeline("era").stages}
    assert not load_pipeline("era").uses_image
    assert stages["explain"].node.inputs["scene"] == "look.output"
    assert stages["replan"].node.inputs["scene"] == "look.output"


def test_era_plus_explains_from_text_alone() -> None:
    stages = {s.id: s for s in load_pipeline("era-plus").stages}
    assert "scene" not in stages["explain"].node.inputs
    assert not stages["explain"].spec.inputs["scene"].required


def test_default_model_fills_stages_without_a_model_and_dollar_model() -> None:
    pipeline = load_pipeline("lera", default_model="openai/gpt-4o")
    assert {s.id: s.model for s in pipeline.stages} == dict.fromkeys(["look", "explain", "replan"], "openai/gpt-4o")
    assert all(s.node.model == s.model for s in pipeline.stages)
    assert pipeline.spec.stages["look"].model == "${model}"  # the file as written stays visible
    assert all(s.model is None for s in load_pipeline("lera").stages)


def test_overrides_set_models_decoding_and_schema_before_validation() -> None:
    pipeline = load_pipeline(
        "lera",
        default_model="reference",
        overrides=["stages.look.model=gemini/gemini-1.5-pro", "stages.replan.decoding.max_tokens=99", "stages.replan.reasks=4"],
    )
    stages = {s.id: s for s in pipeline.stages}
    assert stages["look"].model == "gemini/gemini-1.5-pro"
    assert stages["explain"].model == "reference"
    assert stages["replan"].decoding.max_tokens == 99
    assert stages["replan"].decoding.temperature is None  # the rest comes from the spec
    assert stages["replan"].reasks == 4


def test_override_with_a_typo_gets_a_suggestion() -> None:
    with pytest.raises(PipelineError) as info:
        load_pipeline("lera", overrides=["stages.lok.model=x"])
    assert info.value.suggestion == "look"
    assert "--set stages.lok.model=x" in str(info.value)
    with pytest.raises(PipelineError) as info:
        load_pipeline("lera", overrides=["stages.look.modle=x"])
    assert info.value.suggestion == "model"


def test_override_values_are_validated_like_the_file() -> None:
    with pytest.raises(PipelineError, match="less than or equal to 2"):
        load_pipeline("lera", overrides=["stages.look.decoding.temperature=9"])
    with pytest.raises(PipelineError, match="no action schema named 'virtualhom'"):
        load_pipeline("lera", overrides=["action_schema=virtualhom"])


def test_override_can_rewire_an_input() -> None:
    pipeline = load_pipeline("lera", overrides=["stages.look.inputs.plan=input.plan"])
    assert pipeline.stages[0].node.inputs["plan"] == "input.plan"
    with pytest.raises(PipelineError, match="is a plan slot"):
        load_pipeline("lera", overrides=["stages.look.inputs.plan=input.instruction"])


def test_malformed_override_is_a_usage_error() -> None:
    with pytest.raises(UsageError):
        load_pipeline("lera", overrides=["stages.look.model"])


def test_unknown_pipeline_name_suggests_a_close_one() -> None:
    with pytest.raises(PipelineError) as info:
        load_pipeline("lerra")
    assert info.value.suggestion == "lera"


def _write(tmp: Path, text: str) -> Path:
    path = tmp / "p.yaml"
    path.write_text(text)
    return path


def test_stages_run_after_what_they_read_whatever_the_file_order(tmp_path: Path) -> None:
    path = _write(tmp_path, """\
name: reordered
stages:
  replan:
    uses: replan_plus
    inputs: {explanation: explain.output, instruction: input.instruction, plan: input.remaining_plan,
             available_actions: input.available_actions, examples: input.examples}
  explain:
    uses: explain_plus
    inputs: {scene: look.output, instruction: input.instruction, plan: input.remaining_plan}
  look:
    uses: look_plus
    inputs: {image: input.image, instruction: input.instruction, failed_action: input.failed_action}
output: replan.output
""")
    assert [s.id for s in load_pipeline(path).stages] == ["look", "explain", "replan"]


def test_a_three_stage_cycle_is_named_in_reading_order(tmp_path: Path) -> None:
    path = _write(tmp_path, """\
name: loop
stages:
  a: {uses: explain_plus, inputs: {instruction: input.instruction, plan: input.plan, scene: c.output}}
  b: {uses: explain_plus, inputs: {instruction: input.instruction, plan: input.plan, scene: a.output}}
  c: {uses: explain_plus, inputs: {instruction: input.instruction, plan: input.plan, scene: b.output}}
  r: {uses: replan_plus, inputs: {instruction: input.instruction, plan: input.plan, explanation: c.output,
                             available_actions: input.available_actions, examples: input.examples}}
output: r.output
""")
    with pytest.raises(PipelineError) as info:
        load_pipeline(path)
    assert "cycle: a -> b -> c -> a" in str(info.value)


def test_a_plan_output_may_feed_a_text_slot(tmp_path: Path) -> None:
    path = _write(tmp_path, """\
name: two-replans
stages:
  draft:
    uses: replan_plus
    inputs: {instruction: input.instruction, plan: input.remaining_plan,
             available_actions: input.available_actions, examples: input.examples}
  final:
    uses: replan_plus
    inputs: {explanation: draft.output, instruction: input.instruction, plan: draft.output,
             available_actions: input.available_actions, examples: input.examples}
output: final.output
""")
    pipeline = load_pipeline(path)
    assert [s.id for s in pipeline.stages] == ["draft", "final"]


def test_a_broken_template_in_a_user_stage_spec_fails_at_load(tmp_path: Path) -> None:
    stages = tmp_path / "stages"
    stages.mkdir()
    (stages / "mine.yaml").write_text("name: mine\ninputs: {instruction: {kind: text}}\noutput: plan\ntemplate: mine.j2\n")
    (stages / "mine.j2").write_text("{% block user %}{{ instruction }{% endblock %}")
    path = _write(tmp_path, "name: x\nstages:\n  m: {uses: mine, inputs: {instruction: input.instruction}}\noutput: m.output\n")
    with pytest.raises(TemplateError) as info:
        load_pipeline(path, search_path=[tmp_path])
    assert info.value.location is not None and info.value.location.path.endswith("mine.j2")


def test_a_pipeline_file_finds_stage_specs_next_to_it(tmp_path: Path) -> None:
    assert load_pipeline(_schema_free_pipeline(tmp_path)).stages[0].spec.name == "mine"


VOTE_PIPELINE = """\
name: voting
stages:
  look:
    uses: look_plus
    inputs: {image: input.image, instruction: input.instruction, failed_action: input.failed_action}
  replan:
    uses: replan_plus
    samples: 5
    vote: {vote}
    inputs: {scene: look.output, instruction: input.instruction, plan: input.remaining_plan,
             available_actions: input.available_actions, examples: input.examples}
output: replan.output
"""


def test_samples_and_vote_resolve_and_default_to_majority(tmp_path: Path) -> None:
    stage = load_pipeline(_write(tmp_path, VOTE_PIPELINE.replace("{vote}", "first_valid"))).stages[-1]
    assert (stage.samples, stage.vote) == (5, "first_valid")
    path = _write(tmp_path, VOTE_PIPELINE.replace("    vote: {vote}\n", ""))
    assert load_pipeline(path).stages[-1].vote == "majority"
    one = load_pipeline(path, overrides=["stages.replan.samples=1"]).stages[-1]
    assert (one.samples, one.vote) == (1, None)
    plain = load_pipeline("ra").stages[-1]
    assert (plain.samples, plain.vote) == (1, None)


def test_a_bad_vote_points_at_its_line_and_column(tmp_path: Path) -> None:
    path = _write(tmp_path, VOTE_PIPELINE.replace("{vote}", "majorty"))
    with pytest.raises(PipelineError) as info:
        load_pipeline(path)
    assert str(info.value).startswith(f"{path}:9:11")
    assert "majority" in str(info.value)


@pytest.mark.parametrize("value, needle", [("0", "greater than or equal to 1"), ("many", "integer"),
                                          ("33", "less than or equal to 32")])
def test_a_bad_samples_value_points_at_its_line_and_column(tmp_path: Path, value: str, needle: str) -> None:
    path = _write(tmp_path, VOTE_PIPELINE.replace("{vote}", "majority").replace("samples: 5", f"samples: {value}"))
    with pytest.raises(PipelineError) as info:
        load_pipeline(path)
    assert str(info.value).startswith(f"{path}:8:14") and needle in str(info.value)


def test_samples_on_a_text_stage_is_refused_where_it_is_written(tmp_path: Path) -> None:
    text = VOTE_PIPELINE.replace("{vote}", "majority").replace(
        "    inputs: {image", "    samples: 3\n    inputs: {image")
    path = _write(tmp_path, text)
    with pytest.raises(PipelineError) as info:
        load_pipeline(path)
    assert str(info.value).startswith(f"{path}:5:5") and "'samples' only applies" in str(info.value)


def test_a_bad_vote_from_set_names_the_override() -> None:
    with pytest.raises(PipelineError) as info:
        load_pipeline("ra-vote", overrides=["stages.replan.vote=best"])
    assert "--set stages.replan.vote=best" in str(info.value)
    assert load_pipeline("ra-vote", overrides=["stages.replan.vote=majority_valid"]).stages[-1].vote == "majority_valid"


def _schema_free_pipeline(tmp_path: Path) -> Path:
    (tmp_path / "pipelines").mkdir()
    (tmp_path / "stages").mkdir()
    (tmp_path / "stages" / "mine.yaml").write_text(
        "name: mine\ninputs: {instruction: {kind: text}}\noutput: plan\ntemplate: mine.j2\n"
    )
    (tmp_path / "stages" / "mine.j2").write_text("{% block user %}{{ instruction }}{% endblock %}")
    path = tmp_path / "pipelines" / "p.yaml"
    path.write_text("name: x\nstages:\n  m: {uses: mine, inputs: {instruction: input.instruction}}\noutput: m.output\n")
    return path


def test_a_pipeline_that_names_no_schema_takes_the_environment_s(tmp_path: Path) -> None:
    path = _schema_free_pipeline(tmp_path)
    assert load_pipeline(path, action_schema="virtualhome").action_schema.name == "virtualhome"
    alone = load_pipeline(path)  # no environment: the default environment's schema
    assert alone.spec.action_schema == alone.action_schema.name == "tabletop"


def test_the_fallback_schema_is_the_default_environment_s() -> None:
    from lera_flow.envs import get_entry
    from lera_flow.evaluation.run_spec import RunSpec
    from lera_flow.pipeline.loader import DEFAULT_ACTION_SCHEMA

    assert DEFAULT_ACTION_SCHEMA == get_entry(RunSpec.model_fields["env"].default).action_schema
