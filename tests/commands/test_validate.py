"""``lera-flow validate``: ok lines for good files, located errors and exit 2 for bad ones."""

from __future__ import annotations

from pathlib import Path

import pytest

from lera_flow.cli import main
from lera_flow.commands.validate import detect_kind

ROOT = Path(__file__).resolve().parents[2]
CORPUS = ROOT / "tests" / "bad_inputs" / "config"
SHIPPED = sorted(
    str(p) for folder in ("pipelines", "stages", "action_schemas") for p in (ROOT / folder).glob("*.yaml")
)


def test_every_shipped_file_validates(capsys: pytest.CaptureFixture[str]) -> None:
    assert len(SHIPPED) >= 10
    assert main(["validate", *SHIPPED]) == 0
    out = capsys.readouterr().out
    assert out.count("ok: ") == len(SHIPPED)


def test_a_bad_file_prints_location_and_suggestion_and_exits_2(capsys: pytest.CaptureFixture[str]) -> None:
    bad = str(CORPUS / "pipelines" / "dangling_stage_ref.yaml")
    good = str(ROOT / "pipelines" / "lera.yaml")
    assert main(["validate", good, bad]) == 2
    captured = capsys.readouterr()
    assert f"ok: {good}" in captured.out
    assert "dangling_stage_ref.yaml:11:20:" in captured.err
    assert "Did you mean 'explain.output'?" in captured.err
    assert "Traceback" not in captured.err
    assert "1 of 2 file(s) have errors" in captured.err


def test_every_corpus_file_fails_validation_without_a_traceback(capsys: pytest.CaptureFixture[str]) -> None:
    files = sorted(str(p) for p in CORPUS.glob("*/*.yaml"))
    assert main(["validate", "--search-path", str(CORPUS), *files]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert sum(line.startswith("error: ") for line in captured.err.splitlines()) == len(files)


def test_a_missing_file_is_an_error(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert main(["validate", str(tmp_path / "nope.yaml")]) == 2
    assert "file not found" in capsys.readouterr().err


def test_kind_comes_from_the_folder_or_the_keys(tmp_path: Path) -> None:
    assert detect_kind(ROOT / "stages" / "look.yaml") == "stage"
    loose = tmp_path / "x.yaml"
    loose.write_text("name: x\nstages: {}\noutput: a.output\n")
    assert detect_kind(loose) == "pipeline"
    loose.write_text("name: x\nactions: {}\n")
    assert detect_kind(loose) == "action-schema"


def test_a_file_of_unknown_kind_is_reported(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    loose = tmp_path / "x.yaml"
    loose.write_text("hello: world\n")
    assert main(["validate", str(loose)]) == 2
    assert "cannot tell what kind of file" in capsys.readouterr().err


def _lab(tmp_path: Path, user_block: str) -> tuple[Path, Path]:
    """A pipeline of one plan stage whose template's user block is ``user_block``."""
    (tmp_path / "pipelines").mkdir()
    (tmp_path / "stages").mkdir()
    (tmp_path / "stages" / "probe.yaml").write_text(
        "name: probe\ninputs:\n  instruction: {kind: text}\n  plan: {kind: plan}\n  image: {kind: image}\n"
        "output: plan\ntemplate: probe.j2\n")
    (tmp_path / "stages" / "probe.j2").write_text("{% block user %}\n" + user_block + "\n{% endblock %}\n")
    pipeline = tmp_path / "pipelines" / "probe.yaml"
    pipeline.write_text("name: probe\naction_schema: tabletop\nstages:\n  replan:\n    uses: probe\n"
                        "    inputs: {instruction: input.instruction, plan: input.remaining_plan, image: input.image}\n"
                        "output: replan.output\n")
    return pipeline, tmp_path


@pytest.mark.parametrize("user_block, says", [
    ("{{ image_part(image) }} {{ instruction }}: {{ image }}", "an image cannot be printed as text"),
    ("{{ image_part(image) }} {{ instruction }} {{ plan.steps }}", "undefined"),
    ("{{ image_part(image) }} {% for i in range(10**9) %}{{ i }}{% endfor %}", "render stopped"),
], ids=["image-as-text", "undefined-attribute", "endless-loop"])
def test_what_render_refuses_validate_refuses(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], user_block: str, says: str
) -> None:
    pipeline, lab = _lab(tmp_path, user_block)
    assert main(["render", str(pipeline), "--stage", "replan", "--example", "--search-path", str(lab)]) == 2
    refused = capsys.readouterr().err.strip().splitlines()[0]
    assert says in refused and "probe.j2:2" in refused
    assert main(["validate", "--search-path", str(lab), str(pipeline)]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and refused.split("error: ", 1)[-1] in captured.err


def test_every_problem_of_a_file_is_shown_in_full(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    spec = tmp_path / "stages" / "st.yaml"
    spec.parent.mkdir()
    spec.write_text("name: st\ninputs:\n  a: {kind: txt}\n  b: {kind: imagee}\noutput: txt\ntemplate: st.j2\nreasks: 99\n")
    assert main(["validate", str(spec)]) == 2
    lines = capsys.readouterr().err.splitlines()
    assert lines == [
        f"error: {spec}:3:13: inputs.a.kind: input should be 'text', 'plan', 'action', 'image' or 'images' "
        "(got 'txt'). Did you mean 'text'?",
        f"error: {spec}:4:13: inputs.b.kind: input should be 'text', 'plan', 'action', 'image' or 'images' "
        "(got 'imagee'). Did you mean 'image'?",
        f"error: {spec}:5:9: output: input should be 'text' or 'plan' (got 'txt'). Did you mean 'text'?",
        f"error: {spec}:7:9: reasks: input should be less than or equal to 10 (got 99)",
        "1 of 1 file(s) have errors",
    ]


def test_a_problem_reached_through_several_files_is_shown_once(capsys: pytest.CaptureFixture[str]) -> None:
    folder = CORPUS / "stages"
    assert main(["validate", str(folder / "template_syntax.j2"), str(folder / "template_syntax.yaml")]) == 2
    err = capsys.readouterr().err
    assert err.count("syntax error: Encountered unknown tag 'endblock'") == 1
    assert f"error: {folder / 'template_syntax.yaml'}: the problem shown above for {folder / 'template_syntax.j2'}" in err
    assert "2 of 2 file(s) have errors" in err
