"""The broken task-file corpus: every file gives a located ``TaskFileError``, quickly.

The expectations live in ``tests/bad_inputs/task_files/manifest.yaml``; each
location there was checked by hand against the file once.
"""

from __future__ import annotations

import time
from pathlib import Path

import pytest
import yaml

from lera_flow.envs.virtualhome.task_file import FileSource
from lera_flow.errors import TaskFileError

CORPUS = Path(__file__).resolve().parents[2] / "bad_inputs" / "task_files"
MANIFEST = yaml.safe_load((CORPUS / "manifest.yaml").read_text())


def test_every_file_is_listed() -> None:
    assert {entry["file"] for entry in MANIFEST} == {p.name for p in CORPUS.iterdir() if p.name != "manifest.yaml"}


@pytest.mark.parametrize("entry", MANIFEST, ids=[e["file"] for e in MANIFEST])
def test_broken_task_file_gives_the_located_error(entry: dict) -> None:
    started = time.perf_counter()
    with pytest.raises(TaskFileError) as info:
        FileSource(str(CORPUS / entry["file"]))
    elapsed = time.perf_counter() - started
    err = info.value
    assert err.location is not None
    assert f"{Path(err.location.path).name}:{err.location.line}:{err.location.column}" == entry["at"], str(err)
    for fragment in entry["message"]:
        assert fragment in str(err), (fragment, str(err))
    assert str(err).startswith(str(err.location))
    assert elapsed < 5.0, f"{entry['file']} took {elapsed:.1f} s to refuse"
