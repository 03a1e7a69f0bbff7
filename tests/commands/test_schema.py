"""``lera-flow schema``: JSON Schema from the models, usable by editors."""

from __future__ import annotations

import json

import pytest

from lera_flow.cli import main


@pytest.mark.parametrize(
    "kind,required",
    [("pipeline", {"name", "stages", "output"}), ("stage", {"name", "inputs", "output", "template"})],
)
def test_schema_is_json_with_the_models_fields(kind: str, required: set, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["schema", kind]) == 0
    schema = json.loads(capsys.readouterr().out)
    assert schema["$schema"].startswith("https://json-schema.org/")
    assert required <= set(schema["required"])
    assert "source" not in schema["properties"]  # set by the loader, not written in files
    assert schema.get("additionalProperties") is False


def test_stage_schema_lists_the_input_kinds(capsys: pytest.CaptureFixture[str]) -> None:
    main(["schema", "stage"])
    text = capsys.readouterr().out
    for kind in ("text", "plan", "action", "image", "images"):
        assert f'"{kind}"' in text


def test_action_schema_schema(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["schema", "action-schema"]) == 0
    schema = json.loads(capsys.readouterr().out)
    assert "actions" in schema["properties"]
