"""Runs episodes in worker processes and hands each finished record to the parent.

``--jobs 1`` runs in-process. Otherwise a ``forkserver`` pool (``spawn`` where
there is none; never a plain fork of a process that may hold threads or a
PyBullet client) runs ``run_episode``; workers ignore SIGINT so Ctrl-C reaches
only the parent, which terminates the pool.
Each worker builds its environment before the first episode (a warm-up);
model-call slots and the run's budget are shared across workers (Manager objects).
"""

from __future__ import annotations

import multiprocessing as mp
import os
import signal
from typing import Any, Callable, Iterable, Mapping, Sequence

from lera_flow.agent.episode import EpisodeSettings, prepare, run_episode
from lera_flow.agent.records import EpisodeRecord
from lera_flow.evaluation.limits import install_shared_limits, new_ledger

LOCAL_PROVIDERS = frozenset({"reference", "scripted"})
"""Providers answered in-process: no slot sharing needed."""


def _context(env: str, remote: bool) -> Any:
    """``forkserver`` with the heavy modules preloaded (each worker is forked from a
    clean single-threaded server that already imported them, instead of importing
    PyBullet and litellm again); ``spawn`` where forkserver does not exist."""
    if "forkserver" not in mp.get_all_start_methods():
        return mp.get_context("spawn")
    from lera_flow.envs import environment_names, get_entry

    preload = ["lera_flow.evaluation.pool", "lera_flow.pipeline.runner", "lera_flow.router"]
    if env in environment_names():
        preload.append(get_entry(env).factory.partition(":")[0])
    if remote:
        os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")  # before litellm loads
        preload.append("litellm")
    ctx = mp.get_context("forkserver")
    ctx.set_forkserver_preload(preload)  # no effect once this process's server runs
    return ctx


def _init_worker(shared: Mapping[str, Any] | None, ledger: tuple[Any, Any]) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    install_shared_limits(shared, ledger)


def _prepare(samples: Sequence[EpisodeSettings], remote: bool) -> None:
    """Get this process ready before its first episode: build the scene (one reset),
    load each pipeline and router, import litellm if a remote provider is used."""
    for sample in samples:
        prepare(sample)
    if remote:
        _warm_litellm()


def _warm_up(job: tuple[Any, list[EpisodeSettings], bool]) -> None:
    """A worker's warm-up; the barrier makes each worker take exactly one."""
    barrier, samples, remote = job
    _prepare(samples, remote)
    barrier.wait(timeout=600)


def _distinct(settings: Sequence[EpisodeSettings]) -> list[EpisodeSettings]:
    """One settings value per (env, pipeline, model, router) combination."""
    seen: dict[str, EpisodeSettings] = {}
    for item in settings:
        key = item.model_dump_json(include={"env", "env_options", "pipeline", "overrides", "model",
                                            "search_path", "router"})
        seen.setdefault(key, item)
    return list(seen.values())


def _warm_litellm() -> None:
    """Import litellm and run one offline mock completion: its first call lazily
    imports and builds much more (about 2 s of CPU), which would otherwise land
    inside the first episode of every worker."""
    from lera_flow.router.litellm_provider import import_litellm

    try:
        import_litellm().completion(
            model="openai/warm-up", messages=[{"role": "user", "content": "warm-up"}],
            mock_response="ok", api_key="none",
        )
    except Exception:  # best effort: a failed warm-up only costs time later
        pass


def run_episodes(
    settings: Sequence[EpisodeSettings],
    *,
    jobs: int,
    on_record: Callable[[EpisodeRecord], None],
    providers: Iterable[str] = (),
    max_concurrency: int = 4,
    on_ready: Callable[[], None] | None = None,
) -> None:
    """Run every episode; call ``on_record`` in the parent as each one finishes.

    ``providers``: model providers the episodes call; each gets one semaphore of
    ``max_concurrency`` slots shared by all workers. ``on_ready`` is called once
    every worker has started and built its environment (before any episode).
    """
    if not settings:
        return
    remote = sorted({p for p in providers if p not in LOCAL_PROVIDERS})
    if jobs <= 1 or len(settings) == 1:
        install_shared_limits(None)
        _prepare(_distinct(settings), bool(remote))
        if on_ready is not None:
            on_ready()
        for item in settings:
            on_record(run_episode(item))
        return
    ctx = _context(settings[0].env, bool(remote))
    processes = min(jobs, len(settings))
    manager = ctx.Manager()
    try:
        shared = {p: manager.BoundedSemaphore(max_concurrency) for p in remote} or None
        ledger = new_ledger(manager)
        pool = ctx.Pool(processes=processes, initializer=_init_worker, initargs=(shared, ledger))
        try:
            barrier = manager.Barrier(processes)
            pool.map(_warm_up, [(barrier, _distinct(settings), bool(remote))] * processes, chunksize=1)
            if on_ready is not None:
                on_ready()
            for record in pool.imap_unordered(run_episode, settings, chunksize=1):
                on_record(record)
        finally:
            # every result is in (or we are stopping): idle workers need no clean exit,
            # and their atexit hooks (litellm, PyBullet) take seconds
            pool.terminate()
            pool.join()
    finally:
        manager.shutdown()
