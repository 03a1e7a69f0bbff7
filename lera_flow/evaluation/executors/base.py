"""What every executor runs: a picklable ``WorkerRecipe`` that a worker turns into an ``EpisodeRunner``.

A worker (a process, a Ray actor, or the calling process) calls
``plan.start(limits)`` once, which builds and warms what its episodes share,
then ``runner.run(key)`` from as many threads as it runs episodes at once.
"""

from __future__ import annotations

from typing import Callable, Protocol, Sequence

from lera_flow.agent.records import EpisodeKey, EpisodeRecord
from lera_flow.router.run_limits import RunLimits

OnRecord = Callable[[EpisodeRecord], None]


class EpisodeRunner(Protocol):
    def run(self, key: EpisodeKey) -> EpisodeRecord:
        """Run one episode; thread-safe (a worker runs many at once)."""

    def close(self) -> None: ...


class WorkerRecipe(Protocol):
    """Picklable description of a worker's shared parts."""

    def preload(self) -> Sequence[str]:
        """Modules a fork server should import before it forks workers."""

    def start(self, limits: RunLimits) -> EpisodeRunner:
        """Build and warm up the worker's runner (once per worker)."""
