"""Agent loop behaviour with the symbolic fake environment."""

from __future__ import annotations

from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.agent.checker import Checker
from lera_flow.agent.loop import Agent
from lera_flow.errors import SimulationError
from lera_flow.pipeline.pipeline_spec import FrameHistory
from lera_flow.pipeline.result import ReplanFailure, ReplanInputs, ReplanResult

from tests.agent.fake_env import FakeEnv


class CorrectReplanner:
    """Returns the fake env's correct plan; remembers every input it saw."""

    def __init__(self, env: FakeEnv) -> None:
        self.env = env
        self.seen: list[ReplanInputs] = []

    def __call__(self, inputs: ReplanInputs) -> ReplanResult:
        self.seen.append(inputs)
        return ReplanResult(pipeline="fake", plan=self.env.correct_plan())


def agent(env, replanner=None, flip_p=0.0, **kw) -> Agent:
    return Agent(env, replanner=replanner, checker=Checker(flip_p, task=1, run=0), **kw)


def test_oracle_skips_failed_action_and_continues() -> None:
    env = FakeEnv(drops={(2, 0): {0}})
    out = agent(env).run(2, 0)
    actions = [str(s.action) for s in out.steps]
    # the failed first place is skipped; the second pick/place pair still runs
    assert actions == [str(a) for a in env._task(2).plan]
    failed = [s for s in out.steps if not s.true_success]
    assert [str(s.action) for s in failed] == ["place('blue bowl')", "done()"]
    assert all(s.skipped for s in failed)
    assert [g.satisfied for g in out.goals] == [False, True]
    assert out.replans == [] and out.end_reason == "plan_exhausted"


def test_oracle_without_drops_succeeds() -> None:
    env = FakeEnv(drops={})
    out = agent(env).run(3, 0)
    assert out.end_reason == "done" and all(g.satisfied for g in out.goals)


def test_replan_swaps_plan_and_executes_it_from_its_first_action() -> None:
    env = FakeEnv(drops={(1, 0): {0}})
    replanner = CorrectReplanner(env)
    out = agent(env, replanner).run(1, 0)
    assert len(out.replans) == 1
    rep = out.replans[0]
    assert str(rep.failed_action) == "place('red bowl')"
    assert rep.old_plan[0] == rep.failed_action  # remaining plan starts with the failed action
    new_steps = [s for s in out.steps if s.plan_index == 1]
    assert [s.action for s in new_steps] == list(rep.new_plan)
    assert new_steps[0].index == rep.step + 1
    assert out.end_reason == "done" and all(g.satisfied for g in out.goals)
    seen = replanner.seen[0]
    assert str(seen.executed_actions) == "locate('cyan block'), pick('cyan block'), locate('red bowl')"
    assert seen.objects == env.objects
    assert seen.plan == env._task(1).plan


def test_replan_limit_ends_episode_after_max_replans() -> None:
    env = FakeEnv(drops={(1, 0): set(range(20))})
    replanner = CorrectReplanner(env)
    out = agent(env, replanner, max_replans=5).run(1, 0)
    assert len(out.replans) == 5 and len(replanner.seen) == 5
    assert out.end_reason == "replan_limit"
    assert not out.goals[0].satisfied


def test_invalid_plan_is_recorded_not_raised() -> None:
    env = FakeEnv(drops={(1, 0): {0}})

    def bad(inputs: ReplanInputs) -> ReplanResult:
        return ReplanResult(pipeline="fake", failure=ReplanFailure(kind="invalid_plan", message="step 2: unknown object"))

    out = agent(env, bad).run(1, 0)
    assert out.end_reason == "invalid_plan"
    assert "unknown object" in out.failure_message
    assert out.replans[0].new_plan is None


def test_privileged_context_is_lazy_and_tied_to_its_replan() -> None:
    env = FakeEnv(drops={(1, 0): {0}})
    replanner = CorrectReplanner(env)
    agent(env, replanner).run(1, 0)
    assert replanner.seen[0].privileged is not None and env.hint_calls == 0  # nobody asked
    hints = replanner.seen[0].privileged.hints()
    assert env.hint_calls == 1 and hints.plan
    assert replanner.seen[0].privileged.hints() is hints and env.hint_calls == 1  # computed once
    assert "opaque" in repr(replanner.seen[0].privileged)


def test_image_rendered_only_when_the_pipeline_uses_it() -> None:
    env = FakeEnv(drops={(1, 0): {0}})
    replanner = CorrectReplanner(env)
    agent(env, replanner, uses_image=False).run(1, 0)
    assert env.observed_images == 0 and replanner.seen[0].image is None
    frames = []
    out = agent(env, replanner, uses_image=True, frame_sink=frames.append).run(1, 0)
    assert env.observed_images == 1 and replanner.seen[-1].image is not None
    assert out.replans[0].frame_sha256 == frames[0].sha256


def test_failed_done_triggers_a_replan() -> None:
    env = FakeEnv(drops={})
    calls = []

    def replan(inputs: ReplanInputs) -> ReplanResult:
        calls.append(inputs)
        return ReplanResult(pipeline="fake", plan=env.correct_plan())

    # a plan that skips the placing: done() fails and must trigger a replan
    task = env.reset(1, 0)
    short = Plan(actions=(Action.of("locate", "cyan block"), Action.of("done")))
    env._task = lambda t: task.model_copy(update={"plan": short})  # type: ignore[method-assign]
    env.reset = lambda t, r: (FakeEnv.reset(env, t, r), env._task(t))[1]  # type: ignore[method-assign]
    out = agent(env, replan).run(1, 0)
    assert str(calls[0].failed_action) == "done()"
    assert out.end_reason == "done" and out.goals[0].satisfied


def test_checker_flip_is_seeded_and_changes_verdicts() -> None:
    a = [Checker(0.3, task=4, run=2).verdict(True) for _ in range(1)]
    c1, c2 = Checker(0.3, task=4, run=2), Checker(0.3, task=4, run=2)
    v1 = [c1.verdict(True) for _ in range(200)]
    v2 = [c2.verdict(True) for _ in range(200)]
    assert v1 == v2 and a[0] == v1[0]
    assert 20 < v1.count(False) < 100
    assert all(Checker(0.0, task=4, run=2).verdict(True) for _ in range(50))


class RecordingEnv(FakeEnv):
    """A fake env that remembers every frame it rendered, in order."""

    def __init__(self, **kw) -> None:  # type: ignore[no-untyped-def]
        super().__init__(**kw)
        self.frames: list = []

    def observe(self, *, image: bool):  # type: ignore[no-untyped-def]
        observation = super().observe(image=image)
        if observation.image is not None:
            self.frames.append(observation.image)
        return observation


def test_frame_history_hands_the_last_frames_oldest_first() -> None:
    env = RecordingEnv(drops={(2, 0): {1}})  # the second place drops: a long history first
    replanner = CorrectReplanner(env)
    out = agent(env, replanner, uses_image=True, frame_history=FrameHistory(count=3, stride=2)).run(2, 0)
    seen = replanner.seen[0]
    failed_at = out.replans[0].step
    history = env.frames[: failed_at + 2]  # the start frame, then one per step up to the failure
    assert seen.images == (history[-5], history[-3], history[-1])
    assert all(a is b for a, b in zip(seen.images, (history[-5], history[-3], history[-1])))
    assert seen.image is history[-1]  # the current frame is the newest one
    assert out.replans[0].frames_sha256 == tuple(i.sha256 for i in seen.images)
    assert out.initial_frame_sha256 == env.frames[0].sha256


def test_without_a_frame_history_only_replans_render() -> None:
    env = RecordingEnv(drops={(2, 0): {1}})
    replanner = CorrectReplanner(env)
    agent(env, replanner, uses_image=True).run(2, 0)
    assert len(env.frames) == 1 and replanner.seen[0].images == ()


def test_executed_in_plan_restarts_with_every_new_plan() -> None:
    env = FakeEnv(drops={(2, 0): {0, 1}})  # the first place drops, and the re-place drops again
    replanner = CorrectReplanner(env)
    agent(env, replanner).run(2, 0)
    first, second = replanner.seen[:2]
    assert first.executed_in_plan == first.executed_actions  # nothing was replanned yet
    assert len(second.executed_in_plan) < len(second.executed_actions)
    assert second.executed_actions.actions[-len(second.executed_in_plan):] == second.executed_in_plan.actions


class FailingEnv(FakeEnv):
    """Raises ``SimulationError`` from ``execute`` after ``ok`` actions, or from ``reset``."""

    def __init__(self, ok: int | None = None, fail_reset: bool = False) -> None:
        super().__init__(drops={})
        self.ok, self.fail_reset, self.executed = ok, fail_reset, 0

    def reset(self, task_id: int, run: int):  # type: ignore[no-untyped-def]
        if getattr(self, "fail_reset", False):  # FakeEnv.__init__ resets once before it is set
            raise SimulationError("the server went away")
        return super().reset(task_id, run)

    def execute(self, action):  # type: ignore[no-untyped-def]
        self.executed += 1
        if self.ok is not None and self.executed > self.ok:
            raise SimulationError("the server went away")
        return super().execute(action)


def test_an_environment_failure_ends_the_episode_with_env_error_and_keeps_the_steps() -> None:
    out = agent(FailingEnv(ok=3)).run(2, 0)
    assert out.end_reason == "env_error" and "went away" in out.failure_message
    assert [str(s.action) for s in out.steps] == [str(a) for a in FakeEnv()._task(2).plan[:3]]
    assert out.goals == ()  # the environment could not say
    early = agent(FailingEnv(fail_reset=True)).run(2, 0)
    assert early.end_reason == "env_error" and early.steps == [] and early.task.task_id == 2


def test_an_env_error_episode_record_is_a_failure_of_its_own_kind() -> None:
    from tests.agent.runs import episode

    record = episode(FailingEnv(ok=2), 1, 0)
    assert record.failure == "env_error" and record.end_reason == "env_error" and not record.success
    assert len(record.steps) == 2 and record.failure_message == "the server went away"


def test_a_replan_without_an_answer_ends_the_episode_with_its_kind() -> None:
    env = FakeEnv(drops={(1, 0): {0}})

    def refusing(inputs: ReplanInputs) -> ReplanResult:
        return ReplanResult(pipeline="fake", failure=ReplanFailure(
            kind="refusal", message="the model refused to answer (stage look, m)", error="NoAnswer", stage="look"))

    out = agent(env, refusing).run(1, 0)
    assert out.end_reason == "refusal" and len(out.replans) == 1
    assert out.failure_message.startswith("the model refused")
