"""Built-in plug-in targets are found without installation; installed entry points win."""

from __future__ import annotations

from importlib.metadata import EntryPoint

import pytest

from lera_flow.entry_points import entry_point_targets


def test_builtins_stand_when_no_entry_point_is_installed() -> None:
    assert entry_point_targets("lera_flow.no-such-group", {"a": "pkg.mod:A"}) == {"a": "pkg.mod:A"}


def test_an_installed_entry_point_wins_over_a_builtin_of_its_name(monkeypatch: pytest.MonkeyPatch) -> None:
    installed = [EntryPoint("a", "other.mod:A", "g"), EntryPoint("b", "other.mod:B", "g")]
    monkeypatch.setattr("importlib.metadata.entry_points", lambda group: installed if group == "g" else [])
    assert entry_point_targets("g", {"a": "pkg.mod:A", "c": "pkg.mod:C"}) == {
        "a": "other.mod:A", "b": "other.mod:B", "c": "pkg.mod:C"}
