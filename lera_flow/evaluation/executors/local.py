"""The local executor: ``--jobs`` worker processes, each running many episodes at once on threads.

Model calls wait on the network, so calls in flight must not cost a process
each: a worker runs up to ``threads`` episodes concurrently (they take turns
on one environment, see ``lera_flow.agent.lease``) and ``--max-concurrency``
bounds the calls in flight over all workers with one shared semaphore.
Workers are forked from a ``forkserver`` that has already imported the heavy
modules (litellm, the simulator), ignore SIGINT, exit when the parent dies,
and are terminated when the parent stops (Ctrl-C, SIGTERM, an error). With
one job the episodes run in this process (threads only), so tests can inject
fakes.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import queue
import signal
import threading
import time
import traceback
from typing import Any, Iterable, Sequence

from lera_flow.agent.records import EpisodeKey, EpisodeRecord
from lera_flow.errors import LeraFlowError
from lera_flow.evaluation.executors.base import EpisodeRunner, OnRecord, WorkerRecipe
from lera_flow.router.run_limits import RunLimits

STOP_GRACE_S = 2.0
"""How long stopped workers get to exit before they are killed."""
PARENT_CHECK_S = 1.0


class WorkerCrashed(RuntimeError):
    """A worker failed outside any episode's own error handling (a bug)."""


def context(plan: WorkerRecipe) -> Any:
    """``forkserver`` with the plan's heavy modules preloaded (``spawn`` where it does not exist)."""
    if "forkserver" not in mp.get_all_start_methods():
        return mp.get_context("spawn")
    from lera_flow.router.litellm_provider import use_local_copies

    use_local_copies()  # before the server imports litellm
    ctx = mp.get_context("forkserver")
    ctx.set_forkserver_preload(["lera_flow.evaluation.executors.local", *plan.preload()])
    return ctx


def run_local(
    plan: WorkerRecipe,
    keys: Sequence[EpisodeKey],
    *,
    jobs: int,
    threads: int,
    limits: RunLimits,
    ctx: Any,
    on_record: OnRecord,
    on_ready: Any = None,
) -> None:
    """Run every episode of ``keys``; ``on_record`` is called in this thread as each finishes.

    ``limits`` must come from ``ctx`` (``RunLimits.for_processes(ctx, ...)``).
    ``on_ready()`` is called once every worker has warmed up, before any episode.
    """
    if not keys:
        return
    jobs = max(1, min(jobs, len(keys)))
    threads = max(1, min(threads, -(-len(keys) // jobs)))
    if jobs == 1:
        _run_in_process(plan, keys, threads, limits, on_record, on_ready)
    else:
        _run_in_workers(plan, keys, jobs, threads, limits, ctx, on_record, on_ready)


# -- in this process ------------------------------------------------------------

def _run_in_process(plan: WorkerRecipe, keys: Sequence[EpisodeKey], threads: int, limits: RunLimits,
                    on_record: OnRecord, on_ready: Any) -> None:
    runner = plan.start(limits)
    try:
        if on_ready is not None:
            on_ready()
        if threads == 1:
            for key in keys:
                on_record(runner.run(key))
            return
        results: queue.Queue[tuple[str, Any]] = queue.Queue()
        tasks: queue.Queue[EpisodeKey | None] = queue.Queue()
        for key in keys:
            tasks.put(key)
        for _ in range(threads):
            tasks.put(None)
        stop = threading.Event()
        for index in range(threads):  # daemon threads: Ctrl-C never waits for a model call
            threading.Thread(target=_thread_loop, args=(runner, tasks, results.put, stop),
                             name=f"episode-{index}", daemon=True).start()
        finished = 0
        error: BaseException | None = None
        try:
            while finished < threads:  # after an error, the episodes in flight still finish and are kept
                kind, payload = results.get()
                if kind == "record":
                    on_record(payload)
                elif kind == "done":
                    finished += 1
                elif error is None:
                    error = payload
                    stop.set()
        finally:
            stop.set()
        if error is not None:
            raise error
    finally:
        runner.close()


def _thread_loop(runner: EpisodeRunner, tasks: Any, put: Any, stop: threading.Event,
                 encode: bool = False) -> None:
    """One episode thread: take keys until the sentinel; report each record or error."""
    try:
        while not stop.is_set():
            key = tasks.get()
            if key is None:
                break
            try:
                record = runner.run(tuple(key))  # type: ignore[arg-type]
            except LeraFlowError as exc:  # e.g. a replay CacheMiss: the run must stop and say so
                put(("error", exc))
                stop.set()
                break
            except BaseException:  # noqa: BLE001 - a bug: report it with its traceback
                put(("error", WorkerCrashed(traceback.format_exc())))
                stop.set()
                break
            put(("record", record.model_dump_json() if encode else record))
    finally:
        put(("done", None))


# -- in worker processes ----------------------------------------------------------

def _run_in_workers(plan: WorkerRecipe, keys: Sequence[EpisodeKey], jobs: int, threads: int, limits: RunLimits,
                    ctx: Any, on_record: OnRecord, on_ready: Any) -> None:
    tasks = ctx.Queue()
    results = ctx.Queue()
    for key in keys:
        tasks.put(key)
    for _ in range(jobs * threads):
        tasks.put(None)
    workers = [
        ctx.Process(target=worker_main, args=(plan, tasks, results, threads, limits, os.getpid(), dict(os.environ)),
                    name=f"lera-flow-worker-{i}", daemon=True)
        for i in range(jobs)
    ]
    for worker in workers:
        worker.start()
    try:
        ready = finished = 0
        while finished < jobs * threads:
            try:
                kind, payload = results.get(timeout=PARENT_CHECK_S)
            except queue.Empty:
                _check_alive(workers)
                continue
            if kind == "record":
                on_record(EpisodeRecord.model_validate_json(payload))
            elif kind == "ready":
                ready += 1
                if ready == jobs and on_ready is not None:
                    on_ready()
            elif kind == "done":
                finished += 1
            else:
                _drain_records(results, on_record)  # what finished before the error is kept
                raise payload
    finally:
        stop_workers(workers)
        for q in (tasks, results):
            q.cancel_join_thread()
            q.close()


def _drain_records(results: Any, on_record: OnRecord, wait_s: float = 0.2) -> None:
    """Hand on every record already sent by a worker."""
    while True:
        try:
            kind, payload = results.get(timeout=wait_s)
        except queue.Empty:
            return
        if kind == "record":
            on_record(EpisodeRecord.model_validate_json(payload))


def _check_alive(workers: Iterable[Any]) -> None:
    for worker in workers:
        if not worker.is_alive() and worker.exitcode not in (0, None):
            raise WorkerCrashed(f"{worker.name} died (exit code {worker.exitcode}); see the messages above")


def stop_workers(workers: Sequence[Any]) -> None:
    """Terminate ``workers`` (SIGTERM), then kill what is still alive after ``STOP_GRACE_S``."""
    for worker in workers:
        if worker.is_alive():
            worker.terminate()
    deadline = time.monotonic() + STOP_GRACE_S
    for worker in workers:
        worker.join(max(0.0, deadline - time.monotonic()))
    for worker in workers:
        if worker.is_alive():
            worker.kill()
            worker.join(1.0)


def worker_main(plan: WorkerRecipe, tasks: Any, results: Any, threads: int, limits: RunLimits,
                parent_pid: int, environ: dict[str, str]) -> None:
    """A worker process: build the runner once, then run episodes on ``threads`` threads.

    ``environ`` is the parent's environment now: the fork server's is the one it had
    when it started, which may lack a key set since (provider keys are read from it)."""
    os.environ.clear()
    os.environ.update(environ)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    signal.signal(signal.SIGTERM, lambda *_: os._exit(143))  # no cleanup: the parent has stopped us
    threading.Thread(target=_exit_with_parent, args=(parent_pid,), daemon=True).start()
    try:
        runner = plan.start(limits)
    except BaseException as exc:  # noqa: BLE001 - the parent must hear why
        results.put(("error", exc if isinstance(exc, LeraFlowError) else WorkerCrashed(traceback.format_exc())))
        for _ in range(threads):
            results.put(("done", None))
        return
    results.put(("ready", os.getpid()))
    stop = threading.Event()
    pool = [threading.Thread(target=_thread_loop, args=(runner, tasks, results.put, stop, True), daemon=True)
            for _ in range(threads)]
    for thread in pool:
        thread.start()
    for thread in pool:
        thread.join()
    results.close()
    results.join_thread()  # every message is in the pipe before the process ends
    os._exit(0)  # skip interpreter teardown (PyBullet and litellm atexit hooks take seconds)


def _exit_with_parent(parent_pid: int) -> None:
    """A worker must not outlive the run that started it."""
    while True:
        time.sleep(PARENT_CHECK_S)
        try:
            os.kill(parent_pid, 0)
        except ProcessLookupError:
            os._exit(1)
        except PermissionError:  # the pid was reused by another user's process
            os._exit(1)
