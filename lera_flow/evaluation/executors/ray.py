"""The Ray executor (``--executor ray``): the same episodes on Ray actors, for sweeps that outgrow one machine.

Each of ``jobs`` actors builds one ``Runtime`` from the run's ``RunRecipe`` and
runs up to ``threads`` episodes at once (a threaded actor). One ``LimitsActor``
holds the run's semaphore and budget ledger, so ``--max-concurrency`` and
``--budget``/``max_calls`` hold across the cluster. Records come back to this
process, which writes them as the local executor's do, so resume and
summaries are the same. Ctrl-C kills the actors and, for a local instance,
shuts Ray down; a local instance has no dashboard, and its agents are killed as
soon as this process ends (``ray_reaper.py``), so a ``kill -9`` leaves none behind.
Ray is an optional extra: ``pip install 'lera-flow[ray]'``.
"""

from __future__ import annotations

import asyncio
import os
import signal
import threading
from typing import Any, Sequence

from lera_flow.agent.records import EpisodeKey, EpisodeRecord
from lera_flow.errors import BudgetExceeded, UsageError
from lera_flow.evaluation.executors.base import OnRecord, WorkerRecipe
from lera_flow.router.run_limits import RunLimits, budget_error

INSTALL_HINT = "pip install 'lera-flow[ray]'"
SHUTDOWN_THREAD = "lera-flow-ray-shutdown"


def import_ray() -> Any:
    try:
        import ray
    except ImportError:
        raise UsageError(f"--executor ray needs Ray, an optional extra: {INSTALL_HINT}") from None
    return ray


class LimitsState:
    """The state behind the ``LimitsActor``: an asyncio semaphore and the budget counters."""

    def __init__(self, max_concurrency: int) -> None:
        self.semaphore = asyncio.Semaphore(max_concurrency)
        self.calls = 0
        self.reserved = 0
        self.cost = 0.0

    async def acquire(self) -> None:
        await self.semaphore.acquire()

    def release_slot(self) -> None:
        self.semaphore.release()

    def reserve(self, max_calls: int | None, budget_usd: float | None, provider: str, model: str) -> None:
        error = budget_error(max_calls, budget_usd, self.calls, self.reserved, self.cost, provider, model)
        if error is not None:
            raise error
        self.reserved += 1

    def release(self) -> None:
        self.reserved = max(0, self.reserved - 1)

    def spend(self, reserved: bool, cost_usd: float) -> None:
        if reserved:
            self.reserved = max(0, self.reserved - 1)
            self.calls += 1
        self.cost += cost_usd


class RaySemaphore:
    """A ``SemaphoreLike`` whose slots live in the limits actor."""

    def __init__(self, actor: Any) -> None:
        self._actor = actor

    def acquire(self, blocking: bool = True, timeout: float | None = None) -> bool:
        import ray

        ray.get(self._actor.acquire.remote())
        return True

    def release(self) -> None:
        import ray

        ray.get(self._actor.release_slot.remote())


class RayLedger:
    """A ``Ledger`` kept by the limits actor (one budget for the whole cluster)."""

    def __init__(self, actor: Any) -> None:
        self._actor = actor

    def reserve(self, max_calls: int | None, budget_usd: float | None, provider: str, model: str) -> None:
        import ray

        try:
            ray.get(self._actor.reserve.remote(max_calls, budget_usd, provider, model))
        except ray.exceptions.RayTaskError as exc:
            cause = exc.cause if hasattr(exc, "cause") else None
            if isinstance(cause, BudgetExceeded):
                raise cause from None
            raise

    def release(self) -> None:
        import ray

        ray.get(self._actor.release.remote())

    def spend(self, reserved: bool, cost_usd: float) -> None:
        import ray

        ray.get(self._actor.spend.remote(reserved, cost_usd))


class EpisodeWorker:
    """The body of each Ray actor: one ``Runtime``, many episodes at once."""

    def __init__(self, plan: WorkerRecipe, limits_actor: Any, max_concurrency: int, budget_usd: float | None,
                 max_calls: int | None) -> None:
        limits = RunLimits(max_concurrency, budget_usd, max_calls, semaphore=RaySemaphore(limits_actor),
                           ledger=RayLedger(limits_actor))
        self.runner = plan.start(limits)

    def ready(self) -> int:
        return os.getpid()

    def run(self, key: EpisodeKey) -> str:
        return self.runner.run(tuple(key)).model_dump_json()  # type: ignore[arg-type]


def run_on_ray(
    plan: Any,
    keys: Sequence[EpisodeKey],
    *,
    jobs: int,
    threads: int,
    address: str | None,
    on_record: OnRecord,
    on_ready: Any = None,
) -> None:
    """Run every episode of ``keys`` on Ray; ``on_record`` is called here as each finishes."""
    if not keys:
        return
    ray = import_ray()
    for thread in threading.enumerate():  # an earlier run of this process still shutting Ray down
        if thread.name == SHUTDOWN_THREAD:
            thread.join()
    started_here = not ray.is_initialized()
    ours = signal.getsignal(signal.SIGTERM) if threading.current_thread() is threading.main_thread() else None
    if started_here:
        options: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False,
                                   "configure_logging": False}
        if address:
            ray.init(address=address, **options)
        else:
            ray.init(num_cpus=max(jobs, os.cpu_count() or 1), **options)
        if ours is not None:
            signal.signal(signal.SIGTERM, ours)  # ray.init installs its own; SIGTERM stays our Ctrl-C
    router = plan.spec.router
    actors: list[Any] = []
    try:
        limits_actor = ray.remote(LimitsState).options(max_concurrency=1000).remote(router.max_concurrency)
        jobs = max(1, min(jobs, len(keys)))
        worker_class = ray.remote(EpisodeWorker).options(max_concurrency=max(1, threads), num_cpus=1)
        actors = [worker_class.remote(plan, limits_actor, router.max_concurrency, router.budget_usd,
                                      router.max_calls) for _ in range(jobs)]
        ray.get([actor.ready.remote() for actor in actors])  # each has built and warmed its runtime
        if started_here and not address:
            _reap_local_agents(ray)
        if on_ready is not None:
            on_ready()
        pending: dict[Any, int] = {}  # episode future -> index of the actor running it
        busy = [0] * len(actors)
        queue = list(reversed(keys))
        per_actor = max(1, threads) + 1  # one queued behind the running ones: no idle round trip
        while queue or pending:
            while queue and min(busy) < per_actor:
                index = busy.index(min(busy))
                pending[actors[index].run.remote(queue.pop())] = index
                busy[index] += 1
            done, _ = ray.wait(list(pending), num_returns=1)
            for ref in done:
                busy[pending.pop(ref)] -= 1
                try:
                    payload = ray.get(ref)
                except ray.exceptions.RayTaskError as exc:
                    cause = getattr(exc, "cause", None)
                    raise cause if isinstance(cause, BaseException) else exc from None
                on_record(EpisodeRecord.model_validate_json(payload))
    finally:
        for actor in actors:
            ray.kill(actor, no_restart=True)
        if started_here:  # about 1.5 s: let it run while the driver writes the summaries and the report
            threading.Thread(target=ray.shutdown, name=SHUTDOWN_THREAD).start()


def _reap_local_agents(ray: Any) -> None:
    """The local instance's agents die with this process (Ray's would linger 60 s after a kill -9)."""
    from lera_flow.evaluation.executors.ray_reaper import reap_agents_with_us

    try:
        node = ray._private.worker._global_node
        raylet = node.all_processes[ray._private.ray_constants.PROCESS_TYPE_RAYLET][0].process.pid
    except (AttributeError, KeyError, IndexError):  # another Ray layout: its own fate sharing only
        return
    reap_agents_with_us(raylet)
