"""run_episode on each real environment: the env's action schema and vocabulary reach the parser."""

from __future__ import annotations

from lera_flow.agent.episode import EpisodeSettings, run_episode
from lera_flow.envs import make_env, runs_per_task


def _first_changed_episode() -> int:
    env = make_env("virtualhome")
    return next(t.task_id for t in env.tasks() if t.info["variant"] != "original")


def test_virtualhome_lera_reference_repairs_a_changed_episode_without_overrides() -> None:
    task = _first_changed_episode()
    record = run_episode(EpisodeSettings(env="virtualhome", task=task, run=0, pipeline="lera", model="reference"))
    assert record.n_replans >= 1
    assert record.success, record.failure_message
    assert record.family in ("heat", "fridge", "dishwasher")
    # VirtualHome has no camera: models get its text view, and the record keeps it.
    assert record.replans[0].observation


def test_virtualhome_oracle_fails_a_changed_episode() -> None:
    record = run_episode(EpisodeSettings(env="virtualhome", task=_first_changed_episode(), run=0, pipeline="none"))
    assert not record.success
    assert record.n_replans == 0


def test_tabletop_replans_see_only_the_image() -> None:
    # Task 1 run 0..9: find a run with a drop, so that a replan happens.
    for run in range(10):
        record = run_episode(EpisodeSettings(env="tabletop", task=1, run=run, pipeline="lera", model="reference"))
        if record.replans:
            assert record.replans[0].observation == ""
            assert record.replans[0].frame_sha256 is not None
            assert record.success
            return
    raise AssertionError("no run of task 1 dropped the cube")


def test_default_runs_come_from_the_environment() -> None:
    assert runs_per_task("tabletop") == 10
    assert runs_per_task("virtualhome") == 1


def test_the_environment_schema_is_an_override_the_user_can_still_beat() -> None:
    from lera_flow.agent.episode import pipeline_overrides

    assert pipeline_overrides("virtualhome", {}, ()) == ("action_schema=virtualhome",)
    # The user's own --set comes later, so it wins when the loader applies them in order.
    assert pipeline_overrides("tabletop", {}, ("action_schema=mine",)) == (
        "action_schema=tabletop",
        "action_schema=mine",
    )


def test_tabletop_4_frame_pipeline_sees_the_last_four_frames() -> None:
    for run in range(10):
        record = run_episode(EpisodeSettings(env="tabletop", task=1, run=run, pipeline="lera-4frames",
                                             model="reference"))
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
