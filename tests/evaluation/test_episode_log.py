"""episodes.jsonl: append, reload, torn last line, duplicates, corruption."""

from __future__ import annotations

import pytest

from tests.agent.runs import episode
from lera_flow.errors import UserError
from lera_flow.evaluation.episode_log import EpisodeStore

from tests.agent.fake_env import FakeEnv


@pytest.fixture()
def records():
    env = FakeEnv()
    return [episode(env, t, r)
            for t in (1, 2) for r in range(3)]


def test_append_and_load_round_trip(tmp_path, records) -> None:
    with EpisodeStore(tmp_path) as store:
        for rec in records:
            store.append(rec)
    loaded = EpisodeStore(tmp_path).load()
    assert loaded == records


def test_torn_last_line_is_ignored_and_cut_on_repair(tmp_path, records) -> None:
    with EpisodeStore(tmp_path) as store:
        for rec in records[:3]:
            store.append(rec)
    path = tmp_path / "episodes.jsonl"
    whole = path.read_bytes()
    path.write_bytes(whole + records[3].model_dump_json().encode()[:57])  # killed mid-write
    assert EpisodeStore(tmp_path).load() == records[:3]
    assert EpisodeStore(tmp_path).load(repair=True) == records[:3]
    assert path.read_bytes() == whole
    with EpisodeStore(tmp_path) as store:
        store.append(records[3])
    assert EpisodeStore(tmp_path).load() == records[:4]


def test_duplicate_keys_keep_the_first(tmp_path, records) -> None:
    with EpisodeStore(tmp_path) as store:
        store.append(records[0])
        store.append(records[0].model_copy(update={"wall_time_s": 99.0}))
    (only,) = EpisodeStore(tmp_path).load()
    assert only.wall_time_s == records[0].wall_time_s


def test_a_corrupt_middle_line_is_an_error_naming_the_line(tmp_path, records) -> None:
    path = tmp_path / "episodes.jsonl"
    path.write_text(records[0].model_dump_json() + "\n{not json\n" + records[1].model_dump_json() + "\n")
    with pytest.raises(UserError, match=r"episodes.jsonl:2"):
        EpisodeStore(tmp_path).load()


def test_a_record_run_again_replaces_its_env_error_line(tmp_path, records) -> None:
    failed = records[1].model_copy(update={"failure": "env_error", "end_reason": "env_error", "success": False})
    with EpisodeStore(tmp_path) as store:
        for rec in (records[0], failed, records[2], records[1]):
            store.append(rec)
    assert EpisodeStore(tmp_path).load() == records[:3]  # the second try of episode 1 wins, in place
