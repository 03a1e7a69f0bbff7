"""Run independent pieces of a replan side by side: a stage's samples, a graph's branches.

``run_all`` runs calls on threads (at most ``width`` at once) and returns their
results in order; ``run_graph`` starts each stage as soon as the stages it
reads are done and returns exactly what a sequential run in pipeline order
would have kept: every stage up to the first failure in that order. The
router's calls-in-flight limit still holds each model call; this module only
decides what may start. It knows nothing about stages or models.
"""

from __future__ import annotations

from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from typing import Callable, Mapping, Sequence, TypeVar

T = TypeVar("T")


def run_all(calls: Sequence[Callable[[], T]], width: int) -> list[T]:
    """Every call's result, in order; at most ``width`` run at once (1: one after another
    in this thread). Every call runs even if one raises; then the first (in order) raises."""
    if width <= 1 or len(calls) <= 1:
        return [call() for call in calls]
    with ThreadPoolExecutor(max_workers=min(width, len(calls)), thread_name_prefix="lera-sample") as pool:
        futures = [pool.submit(call) for call in calls]
        wait(futures)
    return [f.result() for f in futures]


class Raised:
    """A stage that raised instead of returning: re-raised by the caller in order."""

    def __init__(self, error: BaseException) -> None:
        self.error = error


def run_graph(
    order: Sequence[str],
    reads: Mapping[str, Sequence[str]],
    run: Callable[[str], T],
    failed: Callable[[T], bool],
    width: int,
) -> list[tuple[str, T | Raised]]:
    """Run the stages ``order`` (each after the stages it ``reads``; ``order`` is a
    topological order) and return (stage, outcome) for each stage up to and including
    the first one, in ``order``, that failed or raised.

    With ``width`` 1 this is the sequential loop. Otherwise a stage starts as soon as
    what it reads is done, while no stage before it (in ``order``) has failed; a stage
    after a failed one that already ran is left out, so the result equals the
    sequential one."""
    position = {stage: i for i, stage in enumerate(order)}
    results: dict[str, T | Raised] = {}
    first_failure = len(order)

    def attempt(stage: str) -> T | Raised:
        try:
            return run(stage)
        except Exception as exc:  # re-raised by the caller, in pipeline order
            return Raised(exc)

    def bad(outcome: T | Raised) -> bool:
        return isinstance(outcome, Raised) or failed(outcome)  # type: ignore[arg-type]

    if width <= 1:
        for stage in order:
            results[stage] = attempt(stage)
            if bad(results[stage]):
                first_failure = position[stage]
                break
    else:
        started: set[str] = set()
        running: dict[Future, str] = {}
        with ThreadPoolExecutor(max_workers=width, thread_name_prefix="lera-stage") as pool:
            while True:
                for stage in order:
                    if stage in started or position[stage] >= first_failure:
                        continue
                    if all(d in results and not bad(results[d]) for d in reads.get(stage, ())):
                        started.add(stage)
                        running[pool.submit(attempt, stage)] = stage
                if not running:
                    break
                done, _ = wait(running, return_when=FIRST_COMPLETED)
                for future in done:
                    stage = running.pop(future)
                    results[stage] = future.result()
                    if bad(results[stage]):
                        first_failure = min(first_failure, position[stage])
    return [(stage, results[stage]) for stage in order if position[stage] <= first_failure]
