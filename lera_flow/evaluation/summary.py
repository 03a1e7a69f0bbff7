"""Summaries of a run: Table-I rows per (pipeline, model), per-task metrics, costs.

Computed only from episode records sorted by key, so the result does not
depend on the order in which workers finished. Writing them as Markdown, CSV
and JSON is ``lera_flow.evaluation.writers``.
"""

from __future__ import annotations

import math
from collections import Counter
from typing import Any, Mapping, Sequence

from pydantic import BaseModel, ConfigDict, model_serializer

from lera_flow.agent.records import NOT_TASK_RESULTS, EpisodeRecord
from lera_flow.evaluation.causes import no_answers
from lera_flow.evaluation.metrics import MetricSet, macro_metrics, task_metrics
from lera_flow.evaluation.suite import sort_key

SUMMARY_VERSION = 1
BOOTSTRAP_RESAMPLES = 2000
BOOTSTRAP_SEED = 0


def model_label(model: str) -> str:
    """How tables name ``model`` (the reference replanner says it is privileged, not a VLM)."""
    from lera_flow.router.model_ref import model_ref

    return model_ref(model).label


def agent_label(pipeline: str, names: Mapping[str, str] | None = None) -> str:
    """How tables name an agent: the Oracle; a pipeline's name, which ``names`` gives for a
    pipeline given as a path (``pipeline_names``); else a file's name without its folders
    (``my/lab/pipelines/critic.yaml`` -> ``critic.yaml``)."""
    if pipeline == "none":
        return "Oracle (no replanning)"
    if names and names.get(pipeline):
        return names[pipeline]
    if pipeline.endswith((".yaml", ".yml")):
        return pipeline.replace("\\", "/").rsplit("/", 1)[-1]
    return pipeline


def pipeline_names(resolved_pipelines: Mapping[str, Any]) -> dict[str, str]:
    """Pipeline as given (a name or a path) -> the name its file declares, from a run's
    ``resolved_pipelines`` (keys ``"<pipeline> @ <model>"``)."""
    names: dict[str, str] = {}
    for key, described in resolved_pipelines.items():
        given = key.rsplit(" @ ", 1)[0]
        if isinstance(described, dict) and described.get("name"):
            names[given] = str(described["name"])
    return names


class Usage(BaseModel):
    """Model-call accounting; a None total means every call's value was unknown."""

    model_config = ConfigDict(frozen=True)

    replans: int = 0
    model_calls: int = 0
    """Calls answered by a provider or the cache (each re-ask is a call)."""
    cache_hits: int = 0
    shared_hits: int = 0
    """Cache hits whose answer was recorded for another episode (the shared ``prompt`` scope)."""
    prompt_tokens: int | None = None
    completion_tokens: int | None = None
    tokens_unknown_calls: int = 0
    cost_usd: float | None = None
    cost_unknown_calls: int = 0
    """Calls whose cost is unknown; the cost shown is then a lower bound."""
    wall_time_s: float = 0.0
    """Sum of the episodes' wall times (a run's elapsed time is in RunSummary)."""
    episode_time_mean_s: float | None = None
    episode_time_p95_s: float | None = None
    """One episode's wall time: mean and 95th percentile (None without episodes)."""

    votes: int = 0
    """Calls of a voting stage (``samples: N``): each drew several answers and chose one."""
    samples: int = 0
    """Answers drawn by those calls (each one counted in ``model_calls`` as well)."""
    vote_overruled: int = 0
    """Votes whose plan is not the first draw's answer."""

    @property
    def provider_calls(self) -> int:
        """Calls a provider answered (the rest came from the cache)."""
        return self.model_calls - self.cache_hits

    @property
    def cache_hit_rate(self) -> float | None:
        return 100.0 * self.cache_hits / self.model_calls if self.model_calls else None

    @property
    def samples_per_vote(self) -> float | None:
        return self.samples / self.votes if self.votes else None

    @model_serializer(mode="wrap")
    def _without_unused_votes(self, handler: Any) -> Any:
        """A row that never voted is written as before votes existed."""
        data = handler(self)
        if isinstance(data, dict) and not self.votes:
            for name in ("votes", "samples", "vote_overruled"):
                data.pop(name, None)
        return data


def usage_of(records: Sequence[EpisodeRecord]) -> Usage:
    calls = hits = shared = tokens_unknown = cost_unknown = 0
    prompt = completion = 0
    any_tokens = False
    cost = 0.0
    any_cost = False
    replans = votes = samples = overruled = 0
    for record in records:
        replans += len(record.replans)
        for rep in record.replans:
            for stage in rep.result.stages:
                if stage.vote is not None:
                    votes += 1
                    samples += len(stage.samples)
                    overruled += stage.vote.overruled_first
                calls += stage.attempts
                hits += stage.cache_hits if stage.cache_hits is not None else (stage.attempts * stage.cache_hit)
                shared += stage.shared_hits
                if stage.prompt_tokens is None and stage.completion_tokens is None:
                    tokens_unknown += stage.attempts
                else:
                    any_tokens = True
                    prompt += stage.prompt_tokens or 0
                    completion += stage.completion_tokens or 0
                if stage.cost_usd is None:
                    cost_unknown += stage.attempts
                else:
                    any_cost = True
                    cost += stage.cost_usd
    return Usage(
        replans=replans,
        model_calls=calls,
        cache_hits=hits,
        shared_hits=shared,
        prompt_tokens=prompt if any_tokens else None,
        completion_tokens=completion if any_tokens else None,
        tokens_unknown_calls=tokens_unknown,
        cost_usd=cost if any_cost else None,
        cost_unknown_calls=cost_unknown,
        votes=votes,
        samples=samples,
        vote_overruled=overruled,
        wall_time_s=sum(r.wall_time_s for r in records),
        episode_time_mean_s=sum(r.wall_time_s for r in records) / len(records) if records else None,
        episode_time_p95_s=percentile([r.wall_time_s for r in records], 95) if records else None,
    )


def percentile(values: Sequence[float], q: float) -> float:
    """The ``q``-th percentile by the nearest-rank method (a value that occurred)."""
    ordered = sorted(values)
    rank = max(1, math.ceil(q / 100.0 * len(ordered)))
    return ordered[rank - 1]


def row_model_label(model: str, records: Sequence[EpisodeRecord]) -> str:
    """The row's model, and each stage that used another one (a stage pinned in the pipeline)."""
    pinned: dict[str, str] = {}
    for record in records:
        for rep in record.replans:
            for stage in rep.result.stages:
                if stage.model != model:
                    pinned.setdefault(stage.stage, stage.model)
    label = model_label(model)
    if pinned:
        label += " (" + ", ".join(f"{stage}: {model_label(m)}" for stage, m in pinned.items()) + ")"
    return label


class TaskRow(BaseModel):
    model_config = ConfigDict(frozen=True)

    task: str
    """The task group: the task number on the tabletop, the task type in VirtualHome."""
    metrics: MetricSet


class RowSummary(BaseModel):
    """One Table-I row: a pipeline with a model over the run's scenarios."""

    model_config = ConfigDict(frozen=True)

    pipeline: str
    model: str
    agent_label: str
    model_label: str
    episodes: int
    successes: int
    metrics: MetricSet
    tasks: list[TaskRow]
    failures: dict[str, int]
    """Failure category -> episodes (successes are not listed)."""
    no_answers: dict[str, int] = {}
    """Replans that got no answer, per kind: ``refusal``, ``blocked``, ``empty``."""
    usage: Usage


class RunSummary(BaseModel):
    model_config = ConfigDict(frozen=True)

    version: int = SUMMARY_VERSION
    run: str = ""
    expected_episodes: int
    episodes: int
    """Finished episodes: the ones Table I counts."""
    complete: bool
    rows: list[RowSummary]
    missing: dict[str, int] = {}
    """Episodes that ended in a failure that is not a task result (``NOT_TASK_RESULTS``),
    by category: not counted; ``--resume`` runs them again."""
    elapsed_s: float | None = None
    bootstrap: dict[str, int] = {"resamples": BOOTSTRAP_RESAMPLES, "seed": BOOTSTRAP_SEED}
    cache_scope: str = "episode"
    """``prompt``: equal prompts shared one answer, so runs are not independent samples."""
    model_calls: int = 0
    provider_calls: int = 0
    cache_hits: int = 0
    shared_hits: int = 0

    @property
    def calls_line(self) -> str:
        """What went where, e.g. ``186 model calls: 186 to the provider, 0 from the cache``."""
        line = (f"{self.model_calls} model calls: {self.provider_calls} to the provider, "
                f"{self.cache_hits} from the cache")
        if self.cache_scope == "prompt":
            line += (f" ({self.shared_hits} recorded for other runs; cache scope 'prompt': "
                     "runs are not independent samples)")
        return line


def summarize(
    records: Sequence[EpisodeRecord],
    *,
    pipelines: Sequence[str],
    models: Sequence[str],
    expected_episodes: int,
    run: str = "",
    elapsed_s: float | None = None,
    names: Mapping[str, str] | None = None,
    cache_scope: str = "episode",
) -> RunSummary:
    """The run's Table-I rows; ``names`` labels pipelines given as paths (``pipeline_names``)."""
    every = sorted(records, key=lambda r: sort_key(r.key, pipelines, models))
    ordered = [r for r in every if r.failure not in NOT_TASK_RESULTS]
    missing = Counter(r.failure for r in every if r.failure in NOT_TASK_RESULTS)
    rows: list[RowSummary] = []
    for pipeline in pipelines:
        for model in models[:1] if pipeline == "none" else models:
            group = [r for r in ordered if r.pipeline == pipeline and r.model == model]
            spent = [r for r in every if r.pipeline == pipeline and r.model == model]
            rows.append(
                RowSummary(
                    pipeline=pipeline,
                    model=model,
                    agent_label=agent_label(pipeline, names),
                    model_label="-" if pipeline == "none" else row_model_label(model, group),
                    episodes=len(group),
                    successes=sum(r.success for r in group),
                    metrics=macro_metrics(group, resamples=BOOTSTRAP_RESAMPLES, seed=BOOTSTRAP_SEED),
                    tasks=[
                        TaskRow(task=t, metrics=m)
                        for t, m in task_metrics(
                            group, resamples=BOOTSTRAP_RESAMPLES, seed=BOOTSTRAP_SEED
                        ).items()
                    ],
                    failures=dict(sorted(Counter(r.failure for r in group if r.failure).items())),
                    no_answers=no_answers(group),
                    usage=usage_of(spent),  # what was spent, finished or not
                )
            )
    total = usage_of(every)  # every call made, finished episode or not
    return RunSummary(
        run=run,
        expected_episodes=expected_episodes,
        episodes=len(ordered),
        complete=len(ordered) >= expected_episodes,
        rows=rows,
        missing=dict(sorted(missing.items())),
        elapsed_s=elapsed_s,
        cache_scope=cache_scope,
        model_calls=total.model_calls,
        provider_calls=total.provider_calls,
        cache_hits=total.cache_hits,
        shared_hits=total.shared_hits,
    )


__all__ = ["RunSummary", "RowSummary", "Usage", "summarize"]
