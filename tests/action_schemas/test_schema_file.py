"""``load_action_schema`` checks a file once per content: cached by (resolved path, text hash)."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from lera_flow import resources
from lera_flow.action_schemas import schema_file
from lera_flow.action_schemas.schema_file import load_action_schema


@pytest.fixture
def counted(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """The display paths ``_checked_schema`` was asked to check (one per real read)."""
    calls: list[str] = []
    real = schema_file._checked_schema

    def counting(text: str, shown: str):  # type: ignore[no-untyped-def]
        calls.append(shown)
        return real(text, shown)

    monkeypatch.setattr(schema_file, "_checked_schema", counting)
    monkeypatch.setattr(schema_file, "_LOADED", {})
    return calls


def test_same_file_is_checked_once(counted: list[str]) -> None:
    first = load_action_schema("tabletop")
    second = load_action_schema("tabletop")
    assert first == second and first.name == "tabletop"
    assert len(counted) == 1


def test_a_changed_file_is_read_again(counted: list[str], tmp_path: Path) -> None:
    shipped = resources.find("action_schemas", "tabletop")
    assert shipped is not None
    mine = tmp_path / "mine.yaml"
    shutil.copy(shipped, mine)
    before = load_action_schema(mine)
    load_action_schema(mine)
    assert len(counted) == 1
    mine.write_text(mine.read_text(encoding="utf-8").replace("description:", "description: changed", 1),
                    encoding="utf-8")
    after = load_action_schema(mine)
    assert len(counted) == 2 and after.content_hash() != before.content_hash()


def test_a_copy_elsewhere_is_its_own_entry(counted: list[str], tmp_path: Path) -> None:
    shipped = resources.find("action_schemas", "tabletop")
    assert shipped is not None
    copy = tmp_path / "tabletop.yaml"
    shutil.copy(shipped, copy)
    load_action_schema("tabletop")
    loaded = load_action_schema(copy)
    assert len(counted) == 2 and loaded.source == copy


def test_errors_are_not_cached(counted: list[str], tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nactions: 3\n", encoding="utf-8")
    for _ in range(2):
        with pytest.raises(schema_file.ActionSchemaError):
            load_action_schema(bad)
    assert len(counted) == 2
