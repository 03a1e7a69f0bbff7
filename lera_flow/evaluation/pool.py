"""Runs episodes in worker processes and hands each finished record to the parent.

``--jobs 1`` runs in-process. Otherwise a ``spawn`` pool (no fork of a process
that may hold threads or a PyBullet client) runs ``run_episode``; workers
ignore SIGINT so Ctrl-C reaches only the parent, which terminates the pool.
Model-call limits are shared across workers through Manager semaphores.
"""

from __future__ import annotations

import multiprocessing as mp
import signal
from typing import Any, Callable, Iterable, Mapping, Sequence

from lera_flow.agent.episode import EpisodeSettings, run_episode
from lera_flow.agent.records import EpisodeRecord
from lera_flow.evaluation.limits import install_shared_limits

LOCAL_PROVIDERS = frozenset({"reference", "scripted"})
"""Providers answered in-process: no slot sharing needed."""


def _init_worker(shared: Mapping[str, Any] | None) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    install_shared_limits(shared)


def run_episodes(
    settings: Sequence[EpisodeSettings],
    *,
    jobs: int,
    on_record: Callable[[EpisodeRecord], None],
    providers: Iterable[str] = (),
    max_concurrency: int = 4,
) -> None:
    """Run every episode; call ``on_record`` in the parent as each one finishes.

    ``providers``: model providers the episodes call; each gets one semaphore of
    ``max_concurrency`` slots shared by all workers.
    """
    if not settings:
        return
    if jobs <= 1 or len(settings) == 1:
        install_shared_limits(None)
        for item in settings:
            on_record(run_episode(item))
        return
    ctx = mp.get_context("spawn")
    remote = sorted({p for p in providers if p not in LOCAL_PROVIDERS})
    manager = ctx.Manager() if remote else None
    try:
        shared = (
            {p: manager.BoundedSemaphore(max_concurrency) for p in remote} if manager else None
        )
        pool = ctx.Pool(
            processes=min(jobs, len(settings)), initializer=_init_worker, initargs=(shared,)
        )
        try:
            for record in pool.imap_unordered(run_episode, settings, chunksize=1):
                on_record(record)
            pool.close()
        except BaseException:
            pool.terminate()
            raise
        finally:
            pool.join()
    finally:
        if manager is not None:
            manager.shutdown()
