"""``lera-flow providers``: the provider table, and docs/providers.md agreeing with it."""

from __future__ import annotations

import json
from pathlib import Path

from lera_flow.cli import main
from lera_flow.router.families import FAMILIES

DOC = Path(__file__).resolve().parents[2] / "docs" / "providers.md"


def test_every_family_is_listed_with_its_forms_and_key(capsys) -> None:  # type: ignore[no-untyped-def]
    assert main(["providers", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["providers"]
    assert [r["family"] for r in rows] == [f.name for f in FAMILIES]
    anthropic = next(r for r in rows if r["family"] == "anthropic")
    assert anthropic["url_built"] == "HOST/v1/messages" and anthropic["key_variable"] == "ANTHROPIC_API_KEY"
    assert main(["providers"]) == 0
    text = capsys.readouterr().out
    assert "POST HOST/v1beta/models/MODEL:generateContent" in text and "--api-key-env" in text


def test_the_docs_table_lists_what_the_code_knows() -> None:
    doc = DOC.read_text()
    for family in FAMILIES:
        row = next(line for line in doc.splitlines() if line.startswith(f"| {family.name.split(' ')[0]}")
                   or family.name.startswith("openai-compatible") and line.startswith("| OpenAI-compatible"))
        assert all(f"`{form}`" in row for form in family.forms), (family.name, row)
        assert (family.key_env or "none") in row
