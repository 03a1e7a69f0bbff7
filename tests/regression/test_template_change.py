"""A changed stage template makes a replay fail with a ``CacheMiss`` that names the stage.

The shipped stage spec and template are copied into a temporary search path,
which takes priority over the shipped files; with one word of the template
changed the replay must stop at that stage, never quietly call a model. The
unchanged copy replays fine, so the word is what makes the difference.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from lera_flow.agent.records import EpisodeRecord
from lera_flow.cache.cassettes import import_cassette
from lera_flow.cache.response_store import ResponseCache
from lera_flow.cli import main as lera_flow
from lera_flow.errors import CacheMiss
from lera_flow.resources import find
from lera_flow.stages.loader import load_stage_spec
from tests.agent.runs import episode
from tests.regression import expected
from tests.regression.recordings import recorded_api_base, recording

pytestmark = pytest.mark.regression


def stage_copy(root: Path, stage: str, *, old: str | None = None, new: str | None = None) -> Path:
    """Copy stage ``stage``'s spec and template under ``root/stages``, replacing ``old`` by ``new``."""
    spec_path = find("stages", stage)
    assert spec_path is not None
    spec = load_stage_spec(stage)
    template = spec_path.parent / spec.template
    target = root / "stages"
    target.mkdir(parents=True)
    shutil.copy(spec_path, target / spec_path.name)
    text = template.read_text(encoding="utf-8")
    if old is not None and new is not None:
        assert text.count(old) == 1, f"{template} should contain {old!r} once"
        text = text.replace(old, new)
    (target / template.name).write_text(text, encoding="utf-8")
    return root


def replay_episode(name: str, tmp_path: Path, search_path: Path) -> EpisodeRecord:
    """The first recorded episode of ``name`` that replanned, replayed from its cassette."""
    rec = recording(name)
    cache_dir = tmp_path / "cache"
    with ResponseCache(cache_dir, "record") as cache:
        import_cassette(cache, rec.cassette)
    first = next(e for e in expected.load_episodes(rec.expected_episodes) if e["replans"])
    return episode(
        "tabletop", first["task"], first["run"], pipeline=rec.pipeline, model=rec.model,
        search_path=[str(search_path)],
        router={"cache_mode": "replay", "cache_dir": str(cache_dir), "api_base": recorded_api_base(rec.cassette)},
    )


@pytest.mark.parametrize(
    ("name", "stage", "old", "new"),
    [
        ("lera-sim-vlm", "explain", "Suggest how the problem can be solved", "Suggest how to solve the problem"),
        ("ra-sim-vlm", "replan", "Add no comments", "Add no remarks"),
    ],
)
def test_one_changed_word_is_a_cache_miss_naming_the_stage(
    name: str, stage: str, old: str, new: str, tmp_path: Path
) -> None:
    changed = stage_copy(tmp_path / "changed", stage, old=old, new=new)
    with pytest.raises(CacheMiss) as caught:
        replay_episode(name, tmp_path / "a", changed)
    assert caught.value.stage == stage
    assert f"stage {stage!r}" in str(caught.value)

    unchanged = stage_copy(tmp_path / "unchanged", stage)
    record = replay_episode(name, tmp_path / "b", unchanged)
    assert record.replans and all(s.cache_hit for r in record.replans for s in r.result.stages)


def test_the_cli_reports_the_stage_of_the_miss(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    rec = recording("lera-sim-vlm")
    changed = stage_copy(tmp_path / "changed", "look", old="Study the scene",
                         new="Look at the scene")
    cache_dir = tmp_path / "cache"
    with ResponseCache(cache_dir, "record") as cache:
        import_cassette(cache, rec.cassette)
    code = lera_flow(rec.run_args(mode="replay", cache_dir=cache_dir, out=tmp_path / "run",
                                  api_base=recorded_api_base(rec.cassette), search_path=(str(changed),)))
    assert code != 0
    assert "replay cache miss in stage 'look'" in capsys.readouterr().err
