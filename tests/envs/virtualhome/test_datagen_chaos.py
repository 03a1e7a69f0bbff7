"""The dataset file regenerates byte for byte from the generator and eai-eval's data."""

from __future__ import annotations

import pytest

from lera_flow.envs.virtualhome.chaos_dataset import DATASET_PATH
from lera_flow.envs.virtualhome.datagen import chaos


@pytest.mark.slow
def test_the_shipped_file_regenerates_byte_identically() -> None:
    assert chaos.dataset_bytes(chaos.build_dataset()) == DATASET_PATH.read_bytes()


def test_another_seed_gives_another_assignment_of_changes() -> None:
    from lera_flow.envs.virtualhome.chaos_dataset import load_dataset

    ds = load_dataset()
    props = {n.class_name: list(n.properties) for e in ds.episodes for n in e.changes.add_nodes}
    same = chaos.build_episodes(ds.scene, props, seed=ds.seed)
    assert same == ds.episodes
    other = chaos.build_episodes(ds.scene, props, seed=ds.seed + 1)
    assert [e.change_kind for e in other] != [e.change_kind for e in ds.episodes]


def test_check_mode_reports_a_difference(tmp_path, monkeypatch) -> None:
    out = tmp_path / "chaos.json"
    out.write_bytes(b"{}")
    monkeypatch.setattr(chaos, "build_dataset", lambda: chaos.ChaosDataset.model_validate_json(DATASET_PATH.read_text()))
    assert chaos.main(["--check", "--out", str(out)]) == 1
    assert chaos.main(["--out", str(out)]) == 0
    assert chaos.main(["--check", "--out", str(out)]) == 0
    assert out.read_bytes() == DATASET_PATH.read_bytes()
