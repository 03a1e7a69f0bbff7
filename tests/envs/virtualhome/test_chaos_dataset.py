"""The shipped VirtualHome-ChaOS dataset: size, pairing, and that it behaves as recorded."""

from __future__ import annotations

import collections

from lera_flow.envs.virtualhome.chaos_dataset import DATASET_VERSION, load_dataset


def test_dataset_size_and_pairing() -> None:
    ds = load_dataset()
    assert ds.version == DATASET_VERSION
    bases = collections.defaultdict(list)
    for e in ds.episodes:
        bases[e.base_task].append(e)
    assert len(bases) >= 250
    assert len(ds.episodes) >= 500
    assert [e.episode_id for e in ds.episodes] == list(range(1, len(ds.episodes) + 1))
    for pair in bases.values():
        assert sorted(e.variant for e in pair) == ["changed", "original"]
        original, changed = sorted(pair, key=lambda e: e.variant != "original")
        assert original.plan == changed.plan and original.goals == changed.goals
        assert original.instruction == changed.instruction
        assert original.change_kind is None and original.expected_failure is None
        assert changed.change_kind is not None and changed.expected_failure is not None
        assert changed.changes != original.changes
    assert {e.task_type for e in ds.episodes} == {"heat", "fridge", "dishwasher"}


def test_every_change_kind_is_used_and_fridge_is_never_on() -> None:
    ds = load_dataset()
    kinds = collections.Counter((e.task_type, e.change_kind) for e in ds.episodes if e.change_kind)
    assert kinds[("heat", "appliance_on")] and kinds[("heat", "unplugged")]
    assert kinds[("dishwasher", "appliance_on")] and kinds[("dishwasher", "unplugged")]
    assert all(kinds[(t, "inside_closed_container")] for t in ("heat", "fridge", "dishwasher"))
    fridge = next(n for n in ds.scene.nodes if n.class_name == "freezer")
    for e in ds.episodes:
        for change in e.changes.set_states:
            if change.node == fridge.id:
                assert "ON" not in change.states


def test_scene_has_a_dishwasher_in_the_kitchen() -> None:
    ds = load_dataset()
    dishwashers = [n for n in ds.scene.nodes if n.class_name == "dishwasher"]
    assert len(dishwashers) == 1
    dw = dishwashers[0]
    assert {"CAN_OPEN", "HAS_SWITCH", "HAS_PLUG", "CONTAINERS"} <= set(dw.properties)
    microwave_room = next(b for a, r, b in ds.scene.edges if a == 297 and r == "INSIDE")
    assert (dw.id, "INSIDE", microwave_room) in ds.scene.edges


def test_every_original_ground_truth_plan_succeeds(oracle_runs) -> None:
    originals = [r for r in oracle_runs.values() if r.task.info["variant"] == "original"]
    assert len(originals) >= 250
    for run in originals:
        failed = [(i, o.message) for i, o in enumerate(run.outcomes) if not o.success]
        assert not failed, (run.task.task_id, failed)
        assert run.success, run.task.task_id


def test_every_changed_episode_fails_at_its_recorded_step(oracle_runs, vh_env) -> None:
    ds = vh_env.dataset
    for episode in ds.episodes:
        if episode.variant != "changed":
            continue
        run = oracle_runs[episode.episode_id]
        first = next(i for i, o in enumerate(run.outcomes) if not o.success)
        expected = episode.expected_failure
        assert first == expected.step, (episode.episode_id, first, expected)
        assert expected.message in run.outcomes[first].message
        assert str(run.task.plan[first]).startswith(expected.action.split("]")[0][1:].lower())


def test_oracle_success_rate_is_exactly_the_share_of_unchanged_episodes(oracle_runs) -> None:
    succeeded = {tid for tid, r in oracle_runs.items() if r.success}
    unchanged = {tid for tid, r in oracle_runs.items() if r.task.info["variant"] == "original"}
    assert succeeded == unchanged
    assert len(succeeded) / len(oracle_runs) == len(unchanged) / len(oracle_runs) == 0.5
