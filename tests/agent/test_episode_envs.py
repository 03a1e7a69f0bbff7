"""run_episode on each real environment: the env's action schema and vocabulary reach the parser."""

from __future__ import annotations

from lera_flow.envs import make_env, runs_per_task
from tests.agent.runs import episode


def _first_changed_episode() -> int:
    env = make_env("virtualhome")
    return next(t.task_id for t in env.tasks() if t.info["variant"] != "original")


def test_virtualhome_lera_reference_repairs_a_changed_episode_without_overrides() -> None:
    task = _first_changed_episode()
    record = episode("virtualhome", task, 0, pipeline="lera")
    assert record.n_replans >= 1
    assert record.success, record.failure_message
    assert record.family in ("heat", "fridge", "dishwasher")
    # VirtualHome has no camera: models get its text view, and the record keeps it.
    assert record.replans[0].observation


def test_virtualhome_oracle_fails_a_changed_episode() -> None:
    record = episode("virtualhome", _first_changed_episode(), 0)
    assert not record.success
    assert record.n_replans == 0


def test_tabletop_replans_see_only_the_image() -> None:
    # Task 1 run 0..9: find a run with a drop, so that a replan happens.
    for run in range(10):
        record = episode("tabletop", 1, run, pipeline="lera")
        if record.replans:
            assert record.replans[0].observation == ""
            assert record.replans[0].frame_sha256 is not None
            assert record.success
            return
    raise AssertionError("no run of task 1 dropped the cube")


def test_default_runs_come_from_the_environment() -> None:
    assert runs_per_task("tabletop") == 10
    assert runs_per_task("virtualhome") == 1


def test_the_environment_schema_replaces_the_pipeline_s_unless_the_user_sets_one() -> None:
    from lera_flow.pipeline.loader import load_pipeline

    assert load_pipeline("lera", action_schema="virtualhome").spec.action_schema == "virtualhome"
    assert load_pipeline("lera", action_schema="virtualhome").action_schema.name == "virtualhome"
    mine = load_pipeline("lera", action_schema="virtualhome", overrides=["action_schema=tabletop"])
    assert mine.spec.action_schema == "tabletop"  # the user's --set wins



def test_tabletop_4_frame_pipeline_sees_the_last_four_frames() -> None:
    for run in range(10):
        record = episode("tabletop", 1, run, pipeline="lera-4frames")
        if record.replans:
            replan = record.replans[0]
            # one frame per executed action: the ones after the three actions before the failed
            # place, and the one after it (the current frame, last)
            frames = [s.frame_sha256 for s in record.steps[: replan.step + 1]]
            assert replan.frames_sha256 == tuple(frames[-4:])
            assert replan.frame_sha256 == frames[-1]
            assert record.success
            return
    raise AssertionError("no run of task 1 dropped the cube")
