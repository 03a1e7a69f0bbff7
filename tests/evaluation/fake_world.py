"""Runs the evaluation harness in-process against the fake env and a fake replanner.

``install(monkeypatch)`` makes environment ``fake`` build the given ``FakeEnv``
instance and replaces the runtime's replanner with one that returns the fake
env's correct plan (pipeline ``good``), an invalid plan (``bad``) or a
provider error (``flaky``), a refusal (``refusing``), with stage records that look like a real
pipeline's. Only valid in this process: pass ``jobs=1`` / ``--jobs 1``.
"""

from __future__ import annotations

import hashlib
from typing import Any

from lera_flow.agent.episode import Replanning
from lera_flow.evaluation import harness
from lera_flow.evaluation.run_spec import RunSpec
from lera_flow.evaluation.runtime import Runtime
from lera_flow.pipeline.result import ReplanFailure, ReplanInputs, ReplanResult, StageRecord

from tests.agent import fake_env as fake_env_module
from tests.agent.fake_env import FakeEnv


def _stage(name: str, prompt: str, output: str) -> StageRecord:
    return StageRecord(stage=name, uses=name, model="reference",
                       messages_sha256=hashlib.sha256(prompt.encode()).hexdigest(),
                       prompt_text=prompt, raw_output=output, latency_s=0.001,
                       prompt_tokens=None, completion_tokens=None, cost_usd=0.0)


def _replanner(self: Runtime, pipeline: str, model: str, calls=None):  # type: ignore[no-untyped-def]
    if pipeline == "none":
        return Replanning(None)
    env = self.environment.env

    def replan(inputs: ReplanInputs) -> ReplanResult:
        assert inputs.image is not None and inputs.privileged is not None
        hints = inputs.privileged.hints()
        look = _stage("look", f"<image> {inputs.failed_action} failed. Describe <b>the scene</b>.", hints.failure)
        if pipeline == "flaky":
            return ReplanResult(pipeline="flaky", stages=(look,),
                                failure=ReplanFailure(kind="provider_error", error="ProviderUnavailable",
                                                      stage="look", model=model,
                                                      message="openai (x): 500 [a retry may help]"))
        if pipeline == "refusing":
            return ReplanResult(pipeline="refusing", stages=(look,),
                                failure=ReplanFailure(kind="refusal", error="NoAnswer", stage="look", model=model,
                                                      message="the model refused to answer (stage look, x)"))
        if pipeline == "bad":
            return ReplanResult(pipeline="bad", stages=(look, _stage("replan", "plan?", "pick(unicorn)")),
                                failure=ReplanFailure(kind="invalid_plan", error="PlanError", stage="replan",
                                                      model=model, message="unknown object 'unicorn'"))
        plan = env.correct_plan()  # type: ignore[attr-defined]
        return ReplanResult(pipeline=pipeline, plan=plan, stages=(look, _stage("replan", "new plan?", str(plan))))

    return Replanning(replan, uses_image=True)


def spec(out: Any, **values: Any) -> RunSpec:
    """A ``RunSpec`` for the fake world (in this process, no progress output)."""
    base: dict[str, Any] = dict(env="fake", pipelines=["none", "good"], models=["reference"], tasks="all",
                                runs=6, out=str(out), progress=False, jobs=1)
    base.update(values)
    return RunSpec(**base)


def install(monkeypatch, env: FakeEnv | None = None) -> FakeEnv:  # type: ignore[no-untyped-def]
    env = env or FakeEnv()
    monkeypatch.setattr(fake_env_module, "build_fake_env", lambda options: env)
    monkeypatch.setattr(Runtime, "replanner", _replanner)
    monkeypatch.setattr(
        harness, "resolve_pipelines",
        lambda spec, schema: ({f"{p} @ {m}": {"fake": True} for p in spec.pipelines for m in spec.models}, set()),
    )
    return env
