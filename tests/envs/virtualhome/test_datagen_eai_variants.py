"""The EAI ChaOS variants file regenerates from the generator and eai-eval's data."""

from __future__ import annotations

import pytest

from lera_flow.envs.virtualhome.datagen import eai_variants
from lera_flow.envs.virtualhome.eai_tasks import VARIANTS_PATH, load_variants

PROGRAMS = ("27_2", "1004_2", "1003_2", "384_1", "1057_1", "190_1")
"""A sample across categories and change kinds (the whole file takes about a minute)."""


def test_regenerating_part_of_the_file_gives_the_shipped_variants() -> None:
    part = eai_variants.build_variants(programs=PROGRAMS)
    shipped = tuple(v for v in load_variants().variants if v.program_id in PROGRAMS)
    assert part.variants == shipped
    assert len({v.change_kind for v in shipped}) >= 3
    assert part.seed == load_variants().seed


def test_the_file_is_the_generators_bytes() -> None:
    assert eai_variants.variants_bytes(load_variants()) == VARIANTS_PATH.read_bytes()


def test_check_reports_a_difference(tmp_path, monkeypatch: pytest.MonkeyPatch, capsys) -> None:  # type: ignore[no-untyped-def]
    monkeypatch.setattr(eai_variants, "build_variants", lambda **_: load_variants())
    out = tmp_path / "variants.json"
    out.write_bytes(b"{}")
    assert eai_variants.main(["--check", "--out", str(out)]) == 1
    assert "DIFFERS" in capsys.readouterr().out
    assert eai_variants.main(["--out", str(out)]) == 0
    assert eai_variants.main(["--check", "--out", str(out)]) == 0
