"""The broken-config corpus: every file gives its expected error class, place and message.

The expectations live in ``tests/bad_inputs/config/manifest.yaml``; each
location there was checked by hand against the file once.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from lera_flow import errors
from lera_flow.pipeline.loader import load_pipeline
from lera_flow.stages.loader import load_stage_spec

CORPUS = Path(__file__).resolve().parents[1] / "bad_inputs" / "config"
MANIFEST = yaml.safe_load((CORPUS / "manifest.yaml").read_text())


def _load(relative: str) -> None:
    path = CORPUS / relative
    if relative.startswith("pipelines/"):
        load_pipeline(path, search_path=[CORPUS])
    else:
        load_stage_spec(path)


def test_the_corpus_is_large_and_every_file_is_listed() -> None:
    listed = {entry["file"] for entry in MANIFEST}
    on_disk = {str(p.relative_to(CORPUS)) for p in CORPUS.glob("*/*.yaml")}
    assert listed == on_disk
    assert len(listed) >= 25


@pytest.mark.parametrize("entry", MANIFEST, ids=[e["file"] for e in MANIFEST])
def test_broken_file_gives_the_expected_error(entry: dict) -> None:
    expected_class = getattr(errors, entry["error"])
    with pytest.raises(errors.ConfigError) as info:
        _load(entry["file"])
    err = info.value
    assert type(err) is expected_class, str(err)
    assert err.location is not None
    where = Path(err.location.path).name + f":{err.location.line}"
    if err.location.column is not None:
        where += f":{err.location.column}"
    assert where == entry["at"], str(err)
    for fragment in entry["message"]:
        assert fragment in str(err), (fragment, str(err))
    assert str(err).startswith(str(err.location))
