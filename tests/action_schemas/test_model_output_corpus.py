"""The adversarial model-output corpus: each file gives its manifest outcome, and nothing is evaluated.

Files and expected outcomes: ``tests/bad_inputs/model_outputs/manifest.yaml``.
While parsing, ``eval``/``exec``/``compile``/``ast.literal_eval``/``os.system``
are replaced by tripwires, and the shell payloads in the corpus would create a
sentinel file in the working directory, which must not exist afterwards.
"""

from __future__ import annotations

import ast
import contextlib
import builtins
import os
from pathlib import Path
from typing import Any, Iterator

import pytest
import yaml

from lera_flow.action_schemas.parser import parse_plan
from lera_flow.action_schemas.render import render_plan
from lera_flow.action_schemas.schema_file import load_action_schema
from lera_flow.action_schemas.validator import validate_plan
from lera_flow.errors import PlanError

CORPUS = Path(__file__).resolve().parents[1] / "bad_inputs" / "model_outputs"
MANIFEST: dict[str, Any] = yaml.safe_load((CORPUS / "manifest.yaml").read_text(encoding="utf-8"))
SCHEMA = load_action_schema(MANIFEST["schema"])
SENTINEL = "lera_flow_eval_sentinel"


def test_the_corpus_is_complete() -> None:
    files = {p.name for p in CORPUS.iterdir() if p.name != "manifest.yaml"}
    assert files == set(MANIFEST["cases"])
    assert len(files) >= 30
    assert any(SENTINEL in (CORPUS / f).read_text(encoding="utf-8") for f in files)


class Evaluated(AssertionError):
    """Something tried to evaluate model text."""


@contextlib.contextmanager
def tripwires() -> Iterator[None]:
    """Replace every way of evaluating text with a tripwire, for a short window only.

    The window must stay narrow: importlib and pytest call ``compile`` too, so
    the parser is warmed up (all lazy imports done) before the window opens.
    """

    def tripwire(*args: object, **kwargs: object) -> None:
        raise Evaluated(f"evaluation attempted with {args[:1]!r}")

    saved = {name: getattr(builtins, name) for name in ("eval", "exec", "compile")}
    saved_literal_eval, saved_system = ast.literal_eval, os.system
    try:
        for name in saved:
            setattr(builtins, name, tripwire)
        ast.literal_eval = tripwire  # type: ignore[assignment]
        os.system = tripwire  # type: ignore[assignment]
        yield
    finally:
        for name, value in saved.items():
            setattr(builtins, name, value)
        ast.literal_eval = saved_literal_eval  # type: ignore[assignment]
        os.system = saved_system  # type: ignore[assignment]


@pytest.fixture
def no_evaluation(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> Path:
    parse_plan("[done()]", SCHEMA, MANIFEST["objects"])  # warm up: no lazy import inside the window
    monkeypatch.chdir(tmp_path)
    return tmp_path


@pytest.mark.parametrize("name", sorted(MANIFEST["cases"]))
def test_each_model_output_gives_its_expected_outcome(name: str, no_evaluation: Path) -> None:
    case = MANIFEST["cases"][name]
    text = (CORPUS / name).read_bytes().decode("utf-8")
    try:
        with tripwires():
            plan = parse_plan(text, SCHEMA, MANIFEST["objects"])
    except PlanError as exc:
        assert "error" in case, f"{name}: expected the plan {case.get('plan')}, got {exc}"
        assert case["error"] in exc.reason
        assert exc.step == case["step"]
    else:
        assert "plan" in case, f"{name}: expected a PlanError ({case['error']}), got {render_plan(plan)}"
        assert render_plan(plan) == case["plan"]
        found = [f"{v.step}:{v.rule}" for v in validate_plan(plan, SCHEMA)]
        assert found == case["violations"]
    assert not (no_evaluation / SENTINEL).exists()
    assert list(no_evaluation.iterdir()) == []


def test_the_tripwires_work(no_evaluation: Path) -> None:
    with pytest.raises(Evaluated), tripwires():
        eval("1")  # noqa: S307 - proving the tripwire fires
    assert eval("1") == 1  # noqa: S307 - and that the window closes
