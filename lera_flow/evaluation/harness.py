"""One benchmark run end to end: resolve the config, resume, run the pool, write results.

``execute_run(RunRequest)`` is what ``lera-flow run`` calls: it writes
``run.json``, appends to ``episodes.jsonl`` as episodes finish, and then writes
the summaries and ``report.html``. Ctrl-C leaves a resumable directory (the
summaries say "incomplete") and re-raises ``KeyboardInterrupt``.
"""

from __future__ import annotations

import signal
import threading
import time
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterator

from pydantic import BaseModel, ConfigDict, Field

from lera_flow.agent.episode import (
    ORACLE,
    EpisodeSettings,
    get_env,
    normalized_env_options,
    pipeline_overrides,
    resolved_agent_options,
    stage_models,
)
from lera_flow.agent.options import AgentOptions
from lera_flow.agent.records import EpisodeRecord
from lera_flow.errors import UsageError
from lera_flow.evaluation.config import (
    Experiment,
    RunConfig,
    check_same_experiment,
    load_run_config,
    provenance,
    write_run_config,
)
from lera_flow.evaluation.pool import run_episodes
from lera_flow.evaluation.progress import RunProgress
from lera_flow.evaluation.report import FRAMES_DIR, render_report
from lera_flow.evaluation.store import EPISODES_FILE, RUN_AGAIN, EpisodeStore
from lera_flow.evaluation.suite import parse_tasks, scenario_keys
from lera_flow.evaluation.summary import RunSummary, summarize
from lera_flow.evaluation.writers import write_summaries
from lera_flow.storage import check_directory, ensure_directory, remove_stale_temporaries

INFRASTRUCTURE_FAILURES = frozenset({"provider_error", "budget_exceeded", "env_error"})
"""Failure categories that say the run itself had trouble (exit code 1)."""


class RunRequest(BaseModel):
    """A ``lera-flow run`` invocation, resolved from the command line."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    env: str = "tabletop"
    env_options: dict[str, Any] = Field(default_factory=dict)
    pipelines: list[str] = ["lera"]
    models: list[str] = ["reference"]
    tasks: str = "all"
    runs: int = 10
    jobs: int = Field(1, ge=1)
    out: str
    resume: bool = False
    agent: AgentOptions = AgentOptions()
    overrides: list[str] = []
    search_path: list[str] = []
    router: dict[str, Any] = Field(default_factory=lambda: {"cache_mode": "off"})
    """``RouterSettings`` keyword arguments (never an API key)."""
    progress: bool = True


@dataclass
class RunOutcome:
    run_dir: Path
    summary: RunSummary
    report: Path
    records: list[EpisodeRecord]
    new_episodes: int
    elapsed_s: float = 0.0
    episodes_s: float = 0.0
    """Time from the moment every worker was ready to the last episode."""

    @property
    def infrastructure_failures(self) -> int:
        return sum(1 for r in self.records if r.failure in INFRASTRUCTURE_FAILURES)


@contextmanager
def _deferred_sigint() -> Iterator[None]:
    """Hold SIGINT for the duration of the block, then deliver it as KeyboardInterrupt."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []
    previous = signal.signal(signal.SIGINT, lambda signum, frame: caught.append(signum))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous if previous is not None else signal.default_int_handler)
    if caught:
        raise KeyboardInterrupt


def describe_pipeline(pipeline: Any, model: str) -> dict[str, Any]:
    """The parts of a loaded pipeline that shape its calls (for run.json and resume)."""
    from lera_flow.stages.render import template_hash

    stages = []
    for stage, stage_model in zip(pipeline.stages, stage_models(pipeline, model)):
        stages.append({
            "id": stage.id,
            "uses": stage.node.uses,
            "model": stage_model,
            "inputs": dict(stage.node.inputs),
            "decoding": stage.decoding.model_dump(mode="json"),
            "reasks": stage.reasks,
            "max_output_chars": stage.max_output_chars,
            "template_hash": template_hash(stage.spec),
        })
    return {
        "name": pipeline.name,
        "source": str(pipeline.source) if pipeline.source else None,
        "action_schema": pipeline.spec.action_schema,
        "output": pipeline.spec.output,
        "stages": stages,
    }


def _resolve(req: RunRequest) -> tuple[dict[str, Any], set[str]]:
    from lera_flow.pipeline.loader import load_pipeline
    from lera_flow.router import provider_of

    resolved: dict[str, Any] = {}
    providers: set[str] = set()
    for name in req.pipelines:
        if name == ORACLE:
            continue
        for model in req.models:
            overrides = pipeline_overrides(req.env, req.env_options, tuple(req.overrides))
            pipeline = load_pipeline(name, search_path=tuple(req.search_path),
                                     overrides=overrides, default_model=model)
            resolved[f"{name} @ {model}"] = describe_pipeline(pipeline, model)
            providers.update(provider_of(m) for m in stage_models(pipeline, model))
    return resolved, providers


def _check_unique(values: list[str], flag: str) -> None:
    dupes = sorted({v for v in values if values.count(v) > 1})
    if dupes:
        raise UsageError(f"{flag}: {', '.join(dupes)} given more than once")


def build_config(
    req: RunRequest, tasks: list[int], resolved: dict[str, Any], agent_options: dict[str, Any]
) -> RunConfig:
    from lera_flow.router.settings import redact_url

    execution = {k: v for k, v in req.router.items() if k != "api_key"}
    if execution.get("api_base"):
        execution["api_base"] = redact_url(execution["api_base"])
    execution["jobs"] = req.jobs
    return RunConfig(
        experiment=Experiment(
            env=req.env, env_options=req.env_options, pipelines=req.pipelines, models=req.models,
            tasks=tasks, runs=req.runs, agent_options=agent_options, overrides=req.overrides,
            resolved_pipelines=resolved,
        ),
        execution=execution,
        provenance=provenance(),
    )


def execute_run(req: RunRequest) -> RunOutcome:
    _check_unique(req.pipelines, "--pipeline")
    _check_unique(req.models, "--model")
    req = req.model_copy(update={"env_options": normalized_env_options(req.env, req.env_options)})
    run_dir = check_directory(req.out)  # a folder we cannot write fails before any work
    env = get_env(req.env, req.env_options)
    tasks = parse_tasks(req.tasks, [t.task_id for t in env.tasks()])
    keys = scenario_keys(req.pipelines, req.models, tasks, req.runs)
    resolved, providers = _resolve(req)
    agent = resolved_agent_options(req.env, req.agent)
    config = build_config(req, tasks, resolved, agent.model_dump(mode="json"))

    ensure_directory(run_dir)
    old = load_run_config(run_dir)
    if old is not None and not req.resume:
        raise UsageError(f"{run_dir} already holds a run; add --resume to continue it, or pick another --out")
    if old is None and (run_dir / EPISODES_FILE).exists():
        raise UsageError(f"{run_dir} has {EPISODES_FILE} but no run.json; it is not a lera-flow run directory")
    if old is not None:
        check_same_experiment(old, config, str(run_dir))
    remove_stale_temporaries(run_dir)  # what a killed run left half-written
    if old is None:
        write_run_config(run_dir, config)

    store = EpisodeStore(run_dir)
    wanted = set(keys)
    records = [r for r in store.load(repair=True) if r.key in wanted and r.failure not in RUN_AGAIN]
    finished = {r.key for r in records}
    todo = [k for k in keys if k not in finished]
    settings = [
        EpisodeSettings(
            env=req.env, env_options=req.env_options, task=task, run=run, pipeline=pipeline,
            overrides=tuple(req.overrides), model=model, search_path=tuple(req.search_path),
            router=req.router, agent=agent, frames_dir=str(run_dir / FRAMES_DIR),
        )
        for pipeline, model, task, run in todo
    ]
    progress = RunProgress(len(keys), len(finished), enabled=req.progress)
    new = 0

    def on_record(record: EpisodeRecord) -> None:
        nonlocal new
        with _deferred_sigint():  # a Ctrl-C lands after the line is durable, not inside it
            store.append(record)
            records.append(record)
            new += 1
        progress.update(record)

    started = time.perf_counter()
    ready: list[float] = []
    interrupted = False
    try:
        run_episodes(settings, jobs=req.jobs, on_record=on_record, providers=providers,
                     max_concurrency=int(req.router.get("max_concurrency", 4)),
                     on_ready=lambda: ready.append(time.perf_counter()))
    except KeyboardInterrupt:
        interrupted = True
    finally:
        store.close()
        progress.close()
    ended = time.perf_counter()
    summary = summarize(records, pipelines=req.pipelines, models=req.models,
                        expected_episodes=len(keys), run=run_dir.name, elapsed_s=ended - started)
    write_summaries(run_dir, summary)
    order = {key: i for i, key in enumerate(keys)}
    report = render_report(run_dir, summary, sorted(records, key=lambda r: order[r.key]))
    if interrupted:
        raise KeyboardInterrupt
    return RunOutcome(run_dir=run_dir, summary=summary, report=report, records=records,
                      new_episodes=new, elapsed_s=ended - started,
                      episodes_s=ended - ready[0] if ready else 0.0)
