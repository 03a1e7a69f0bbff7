"""One benchmark run end to end: resolve the spec, resume, run the episodes, write the results.

``execute_run(RunSpec)`` is what ``lera-flow run`` and the Python API call:
it checks everything it can before the first episode, takes the run
directory's lock, writes ``run.json``, appends to ``episodes.jsonl`` as
episodes finish (whatever executor runs them) and then writes the summaries
and ``report.html``. Ctrl-C or SIGTERM leaves a resumable directory (the
summaries say "incomplete") and re-raises ``KeyboardInterrupt``.
"""

from __future__ import annotations

import math
import signal
import sys
import threading
import time
from contextlib import contextmanager
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path
from typing import TYPE_CHECKING, Any, Iterator

from lera_flow.agent.episode import ORACLE_PIPELINE
from lera_flow.agent.records import EpisodeKey, EpisodeRecord
from lera_flow.envs.base import Environment, EnvTraits
from lera_flow.errors import LeraFlowError, UsageError
from lera_flow.evaluation.config import RunConfig, check_same_experiment, load_run_config, provenance, write_run_config
from lera_flow.evaluation.progress import RunProgress
from lera_flow.evaluation.report import FRAMES_DIR, render_report
from lera_flow.evaluation.run_lock import RunLock
from lera_flow.evaluation.runtime import (
    RunRecipe,
    action_schema_of,
    environment_traits,
    load_run_pipeline,
    resolved_agent,
)
from lera_flow.atomic_files import check_directory, ensure_directory, remove_stale_temporaries
from lera_flow.evaluation.episode_log import EPISODES_FILE, RUN_AGAIN, EpisodeStore
from lera_flow.evaluation.run_spec import RunSpec
from lera_flow.evaluation.suite import parse_tasks, scenario_keys
from lera_flow.evaluation.summary import RunSummary, pipeline_names, summarize
from lera_flow.evaluation.writers import write_summaries
from lera_flow.router.model_ref import model_ref

if TYPE_CHECKING:
    from lera_flow.action_schemas.action_schema import ActionSchema

INFRASTRUCTURE_FAILURES = frozenset({"provider_error", "budget_exceeded", "env_error"})
"""Failure categories that say the run itself had trouble (exit code 1)."""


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
def _deferred_interrupts() -> Iterator[None]:
    """Hold SIGINT and SIGTERM for the duration of the block, then raise KeyboardInterrupt."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []
    previous = {s: signal.signal(s, lambda signum, frame: caught.append(signum))
                for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler if handler is not None else signal.SIG_DFL)
    if caught:
        raise KeyboardInterrupt


@contextmanager
def _sigterm_as_interrupt() -> Iterator[None]:
    """SIGTERM behaves like Ctrl-C for the duration of the run (main thread only)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def interrupt(signum: int, frame: Any) -> None:
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous if previous is not None else signal.SIG_DFL)


def describe_pipeline(pipeline: Any, model: str | None = None) -> dict[str, Any]:
    """The parts of a loaded pipeline that shape its calls (for run.json and resume)."""
    stages = [{
        "id": stage.id,
        "uses": stage.node.uses,
        "model": stage.model or model,
        "inputs": dict(stage.node.inputs),
        "decoding": stage.decoding.model_dump(mode="json"),
        "reasks": stage.reasks,
        "max_output_chars": stage.max_output_chars,
        "template_hash": stage.template_hash,
        # only when set, so that run.json of runs without votes reads as before (--resume)
        **({"samples": stage.samples, "vote": stage.vote} if stage.vote is not None else {}),
    } for stage in pipeline.stages]
    return {
        "name": pipeline.name,
        "source": str(pipeline.source) if pipeline.source else None,
        "action_schema": pipeline.spec.action_schema,
        # a schema that came from no file (a remote server's) is told apart by its content
        **({"action_schema_sha256": pipeline.schema_hash} if pipeline.action_schema.source is None else {}),
        "output": pipeline.spec.output,
        "stages": stages,
    }


def resolve_pipelines(spec: RunSpec, action_schema: "str | ActionSchema") -> tuple[dict[str, Any], set[str]]:
    """Every pipeline x model loaded and described, and the models their stages call;
    the models, the API base, the credentials and the search path are checked here."""
    from lera_flow.router.preflight import check_run, check_search_path

    check_search_path(spec.search_path)
    resolved: dict[str, Any] = {}
    models: set[str] = set()
    loaded = []
    for name in spec.pipelines:
        if name == ORACLE_PIPELINE:
            continue
        for model in spec.models:
            pipeline = load_run_pipeline(spec, name, model, action_schema)
            resolved[f"{name} @ {model}"] = describe_pipeline(pipeline, model)
            loaded.append((f"{name} @ {model}", pipeline))
            models.update(stage.model for stage in pipeline.stages if stage.model)
    for model in check_run(models, spec.router, spec.search_path):
        print(f"lera-flow run: note: the cost of {model} is unknown (reported as unknown, not 0); "
              f"give --price {model}=IN,OUT in USD per million tokens to count it", file=sys.stderr)
    from lera_flow.router.vision import pipeline_vision

    shown: set[str] = set()
    for key, pipeline in loaded:  # before any call: a model that may not see the frames it is sent
        resolved[key]["vision"], warnings = pipeline_vision(pipeline, spec.router.vision)
        for line in warnings:
            if line not in shown:
                shown.add(line)
                print(f"lera-flow run: warning: {line}", file=sys.stderr)
    return resolved, models


def default_out() -> str:
    return f"runs/{datetime.now().strftime('%Y%m%d-%H%M%S')}"


def threads_per_worker(spec: RunSpec, remote: bool) -> int:
    """Episodes one worker runs at once: enough to keep ``--max-concurrency`` calls in flight
    over all workers; one when nothing waits on the network."""
    return math.ceil(spec.router.max_concurrency / spec.jobs) if remote else 1


def execute_run(spec: RunSpec, *, environment: Environment | None = None) -> RunOutcome:
    """Run ``spec``. ``environment`` (a test fake, or one already built) runs in this process."""
    run_dir = check_directory(spec.out or default_out())  # a folder we cannot write fails before any work
    spec = spec.model_copy(update={"out": str(run_dir)})
    runs_here = environment is not None or (spec.executor == "local" and spec.jobs == 1)
    if environment is None and runs_here:
        from lera_flow.envs import get_entry

        environment = get_entry(spec.env).build(spec.env_options)  # the episodes run here: build it once
    task_ids, traits, action_schema = _environment_facts(spec, environment)
    spec = spec.model_copy(update={"agent": resolved_agent(spec, traits)})  # resolved once: workers take it
    tasks = parse_tasks(spec.tasks, task_ids)
    runs = spec.runs or traits.runs_per_task  # a remote server's own, from its info()
    keys = scenario_keys(spec.pipelines, spec.models, tasks, runs)
    resolved, models = resolve_pipelines(spec, action_schema)
    remote = not all(model_ref(model).in_process for model in models)
    config = RunConfig(spec=spec, tasks=tasks, runs=runs,
                       resolved_pipelines=resolved, provenance=provenance())

    ensure_directory(run_dir)
    with RunLock(run_dir):
        old = load_run_config(run_dir)
        if old is not None and not spec.resume:
            raise UsageError(f"{run_dir} already holds a run; add --resume to continue it, or pick another --out")
        if old is None and (run_dir / EPISODES_FILE).exists():
            raise UsageError(f"{run_dir} has {EPISODES_FILE} but no run.json; it is not a lera-flow run directory")
        if old is not None:
            check_same_experiment(old, config, str(run_dir))
        remove_stale_temporaries(run_dir)  # what a killed run left half-written
        if old is None:
            write_run_config(run_dir, config)
        return _run(spec, run_dir, keys, environment if runs_here else None, remote, pipeline_names(resolved))


def _environment_facts(spec: RunSpec, environment: Environment | None
                       ) -> tuple[list[int], EnvTraits, "str | ActionSchema"]:
    """The environment's task ids, traits and action schema (a name, or the schema a remote
    server sent), building it here only when it must be: the episodes run here, or its
    entry cannot say without it (a remote server)."""
    if environment is not None:
        return ([t.task_id for t in environment.tasks()], environment_traits(spec, environment),
                action_schema_of(spec, environment))
    from lera_flow.envs import get_entry

    entry = get_entry(spec.env)
    if entry.task_ids is not None:
        traits = entry.traits()
        return list(entry.task_ids(spec.env_options)), traits, traits.action_schema
    probe = entry.build(spec.env_options)  # the workers build their own
    try:
        return [t.task_id for t in probe.tasks()], entry.traits(probe), action_schema_of(spec, probe)
    finally:
        probe.close()


def _run(spec: RunSpec, run_dir: Path, keys: list[EpisodeKey], environment: Environment | None,
         remote: bool, names: dict[str, str]) -> RunOutcome:
    store = EpisodeStore(run_dir)
    wanted = set(keys)
    records = [r for r in store.load(repair=True) if r.key in wanted and r.failure not in RUN_AGAIN]
    finished = {r.key for r in records}
    todo = [k for k in keys if k not in finished]
    progress = RunProgress(len(keys), len(finished), enabled=spec.progress, names=names)
    new = 0

    def on_record(record: EpisodeRecord) -> None:
        nonlocal new
        with _deferred_interrupts():  # a Ctrl-C lands after the line is durable, not inside it
            store.append(record)
            records.append(record)
            new += 1
        progress.update(record)

    started = time.perf_counter()
    ready: list[float] = []
    interrupted = False
    stopped: LeraFlowError | None = None
    try:
        with _sigterm_as_interrupt():
            _execute(spec, run_dir, todo, environment, remote, on_record, lambda: ready.append(time.perf_counter()))
    except KeyboardInterrupt:
        interrupted = True
    except LeraFlowError as exc:  # e.g. a replay miss: the finished episodes stay, the summaries say so
        stopped = exc
    finally:
        store.close()
        progress.close()
    ended = time.perf_counter()
    summary = summarize(records, pipelines=spec.pipelines, models=spec.models, expected_episodes=len(keys),
                        run=run_dir.name, elapsed_s=ended - started, names=names,
                        cache_scope=spec.router.cache_scope)
    write_summaries(run_dir, summary)
    order = {key: i for i, key in enumerate(keys)}
    report = render_report(run_dir, summary, sorted(records, key=lambda r: order[r.key]))
    if interrupted:
        raise KeyboardInterrupt
    if stopped is not None:
        raise stopped
    return RunOutcome(run_dir=run_dir, summary=summary, report=report, records=records,
                      new_episodes=new, elapsed_s=ended - started,
                      episodes_s=ended - ready[0] if ready else 0.0)


def _execute(spec: RunSpec, run_dir: Path, todo: list[EpisodeKey], environment: Environment | None,
             remote: bool, on_record: Any, on_ready: Any) -> None:
    """Hand ``todo`` to the spec's executor."""
    if not todo:
        return
    frames_dir = str(run_dir / FRAMES_DIR)
    warm = tuple({(p, m): (p, m, t, r) for p, m, t, r in todo}.values())
    threads = threads_per_worker(spec, remote)
    plan = RunRecipe(spec=spec, frames_dir=frames_dir, warm_keys=warm, remote=remote, threads=threads)
    router = spec.router
    if spec.executor == "ray":
        from lera_flow.evaluation.executors.ray import run_on_ray

        run_on_ray(plan, todo, jobs=spec.jobs, threads=threads, address=spec.ray_address,
                   on_record=on_record, on_ready=on_ready)
        return
    from lera_flow.evaluation.executors.local import context, run_local
    from lera_flow.router.run_limits import RunLimits

    if environment is not None:  # this process, with the environment we were given
        import multiprocessing as mp

        from lera_flow.evaluation.runtime import Runtime

        limits = RunLimits.for_processes(mp.get_context(), router.max_concurrency, router.budget_usd,
                                         router.max_calls)
        runtime = Runtime(spec, limits=limits, environment=environment, frames_dir=frames_dir)
        runtime.warm_up(warm, remote=remote)
        in_process = _PreparedRecipe(runtime)
        run_local(in_process, todo, jobs=1, threads=threads, limits=limits, ctx=None,
                  on_record=on_record, on_ready=on_ready)
        return
    ctx = context(plan)
    limits = RunLimits.for_processes(ctx, router.max_concurrency, router.budget_usd, router.max_calls)
    run_local(plan, todo, jobs=spec.jobs, threads=threads, limits=limits, ctx=ctx,
              on_record=on_record, on_ready=on_ready)


@dataclass(frozen=True)
class _PreparedRecipe:
    """A ``WorkerRecipe`` whose runtime this process has already built."""

    runtime: Any

    def preload(self) -> list[str]:
        return []

    def start(self, limits: Any) -> Any:
        return self.runtime
