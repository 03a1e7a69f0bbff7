"""Independent pieces run side by side; what comes back equals the sequential run."""

from __future__ import annotations

import threading
import time

import pytest

from lera_flow.pipeline.schedule import Raised, run_all, run_graph

ORDER = ["a", "b", "c", "d"]
READS = {"a": [], "b": [], "c": ["a", "b"], "d": ["c"]}


def test_run_all_keeps_the_order_and_overlaps() -> None:
    barrier = threading.Barrier(3, timeout=5)  # only passes if all three run at once

    def call(i: int):  # type: ignore[no-untyped-def]
        barrier.wait()
        return i * 10

    assert run_all([lambda i=i: call(i) for i in range(3)], width=3) == [0, 10, 20]


def test_run_all_with_width_one_runs_in_this_thread_in_order() -> None:
    seen: list[tuple[int, str]] = []
    run_all([lambda i=i: seen.append((i, threading.current_thread().name)) for i in range(3)], width=1)
    assert [i for i, _ in seen] == [0, 1, 2]
    assert {name for _, name in seen} == {threading.current_thread().name}


def test_run_all_runs_every_call_then_raises_the_first_error() -> None:
    done: list[int] = []

    def call(i: int) -> int:
        time.sleep(0.01 * (3 - i))
        done.append(i)
        if i in (1, 2):
            raise ValueError(f"call {i}")
        return i

    with pytest.raises(ValueError, match="call 1"):
        run_all([lambda i=i: call(i) for i in range(3)], width=3)
    assert sorted(done) == [0, 1, 2]


@pytest.mark.parametrize("width", [1, 4])
def test_the_graph_runs_each_stage_after_what_it_reads(width: int) -> None:
    started: dict[str, float] = {}
    finished: dict[str, float] = {}

    def run(stage: str) -> str:
        started[stage] = time.monotonic()
        time.sleep(0.05)
        finished[stage] = time.monotonic()
        return stage.upper()

    out = run_graph(ORDER, READS, run, lambda o: False, width)
    assert out == [("a", "A"), ("b", "B"), ("c", "C"), ("d", "D")]
    for stage, reads in READS.items():
        assert all(started[stage] >= finished[r] for r in reads)
    overlap = started["b"] < finished["a"] and started["a"] < finished["b"]
    assert overlap is (width > 1)


@pytest.mark.parametrize("width", [1, 4])
def test_a_failure_keeps_what_the_sequential_run_keeps(width: int) -> None:
    order = ["a", "c", "b", "d"]  # c reads a only; b is independent and comes later in order
    reads = {"a": [], "c": ["a"], "b": [], "d": ["b", "c"]}
    out = run_graph(order, reads, lambda s: s, lambda o: o == "c", width)
    assert out == [("a", "a"), ("c", "c")]  # b may have run at width 4, but is left out


def test_an_exception_comes_back_in_its_place() -> None:
    def run(stage: str) -> str:
        if stage == "b":
            raise KeyError("b broke")
        return stage

    out = run_graph(ORDER, READS, run, lambda o: False, 4)
    assert [s for s, _ in out] == ["a", "b"] and isinstance(out[1][1], Raised)
