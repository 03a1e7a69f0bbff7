"""Runs the evaluation harness in-process against the fake env and a fake replanner.

``install(monkeypatch)`` registers the fake environment and replaces pipeline
loading with a replanner that returns the fake env's correct plan (pipeline
``good``) or an invalid plan (pipeline ``bad``), with stage records that look
like a real pipeline's. Only valid for ``--jobs 1`` (workers would not see it).
"""

from __future__ import annotations

import hashlib
from typing import Any

from lera_flow.agent import episode as episode_module
from lera_flow.agent.episode import Replanning, get_env, register_env
from lera_flow.evaluation import harness
from lera_flow.pipeline.result import ReplanFailure, ReplanInputs, ReplanResult, StageRecord

from tests.agent.fake_env import FakeEnv


def _stage(name: str, prompt: str, output: str) -> StageRecord:
    return StageRecord(stage=name, uses=name, model="reference",
                       messages_sha256=hashlib.sha256(prompt.encode()).hexdigest(),
                       prompt_text=prompt, raw_output=output, latency_s=0.001,
                       prompt_tokens=None, completion_tokens=None, cost_usd=0.0)


def _replanner(settings: Any):  # type: ignore[no-untyped-def]
    if settings.is_oracle:
        return Replanning(None)
    env = get_env(settings.env, settings.env_options)

    def replan(inputs: ReplanInputs) -> ReplanResult:
        assert inputs.image is not None and inputs.hints is not None
        look = _stage("look", f"<image> {inputs.failed_action} failed. Describe <b>the scene</b>.",
                      inputs.hints.failure)
        if settings.pipeline == "flaky":
            return ReplanResult(pipeline="flaky", stages=(look,),
                                failure=ReplanFailure(kind="provider_error", message="openai (x): 500 [a retry may help]"))
        if settings.pipeline == "bad":
            return ReplanResult(pipeline="bad", stages=(look, _stage("replan", "plan?", "pick(unicorn)")),
                                failure=ReplanFailure(kind="invalid_plan", message="unknown object 'unicorn'"))
        plan = env.correct_plan()  # type: ignore[attr-defined]
        return ReplanResult(pipeline=settings.pipeline, plan=plan,
                            stages=(look, _stage("replan", "new plan?", str(plan))))

    return Replanning(replan, uses_image=True, wants_hints=True)


def install(monkeypatch, env: FakeEnv | None = None) -> FakeEnv:  # type: ignore[no-untyped-def]
    env = env or FakeEnv()
    register_env("fake", {}, env)
    monkeypatch.setattr(episode_module, "_replanner", _replanner)
    monkeypatch.setattr(
        harness, "_resolve",
        lambda req: ({f"{p} @ {m}": {"fake": True} for p in req.pipelines for m in req.models}, set()),
    )
    return env
