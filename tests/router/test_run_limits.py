"""Run-wide limits shared by worker processes: one semaphore for calls in flight, one budget ledger."""

from __future__ import annotations

import multiprocessing as mp
import threading

import pytest

from lera_flow.errors import BudgetExceeded
from lera_flow.router.request import Completion
from lera_flow.router.run_limits import ProcessLedger, RunLimits, SharedBudgetAccounting


def completion(cost: float | None = 0.01, hit: bool = False) -> Completion:
    return Completion(text="x", provider="openai", model="openai/m", cost_usd=cost, cache_hit=hit)


def test_call_budget_is_shared_between_accountings() -> None:
    ledger = ProcessLedger(mp.get_context())
    a = SharedBudgetAccounting(None, 3, ledger)
    b = SharedBudgetAccounting(None, 3, ledger)
    a.check_budget(provider="openai", model="m")
    a.record(completion(), reserved=True)
    b.check_budget(provider="openai", model="m")
    b.release()  # a failed call gives its reservation back
    b.check_budget(provider="openai", model="m")
    b.record(completion(), reserved=True)
    a.check_budget(provider="openai", model="m")  # reserved, in flight
    with pytest.raises(BudgetExceeded, match="3 model calls"):
        b.check_budget(provider="openai", model="m")
    assert a.totals().calls == 1 and b.totals().calls == 1  # local totals stay per process


def test_cost_budget_counts_known_live_costs_only() -> None:
    ledger = ProcessLedger(mp.get_context())
    a = SharedBudgetAccounting(0.02, None, ledger)
    b = SharedBudgetAccounting(0.02, None, ledger)
    a.check_budget(provider="openai", model="m")
    a.record(completion(0.015), reserved=True)
    b.record(completion(0.5, hit=True))  # a cache hit costs nothing now
    b.record(completion(None), reserved=False)  # unknown cost: cannot be counted
    b.check_budget(provider="openai", model="m")
    b.record(completion(0.01), reserved=True)
    with pytest.raises(BudgetExceeded, match=r"\$0\.0200"):
        a.check_budget(provider="openai", model="m")


def _reserve_many(limits: RunLimits, tries: int, out) -> None:  # type: ignore[no-untyped-def]
    accounting = limits.accounting()
    granted = 0
    for _ in range(tries):
        try:
            accounting.check_budget(provider="openai", model="m")
        except BudgetExceeded:
            continue
        accounting.record(completion(None), reserved=True)
        granted += 1
    out.put(granted)


def test_max_calls_holds_exactly_across_processes() -> None:
    ctx = mp.get_context("forkserver")
    limits = RunLimits.for_processes(ctx, 4, None, 25)
    out = ctx.Queue()
    workers = [ctx.Process(target=_reserve_many, args=(limits, 40, out)) for _ in range(3)]
    for w in workers:
        w.start()
    granted = sum(out.get(timeout=60) for _ in workers)
    for w in workers:
        w.join(timeout=10)
    assert granted == 25 and limits.ledger.calls == 25


def test_one_semaphore_bounds_calls_in_flight_for_every_provider() -> None:
    limits = RunLimits.for_processes(mp.get_context(), 2, None, None)
    limiter = limits.limiter()
    inside = 0
    peak = 0
    lock = threading.Lock()
    gate = threading.Event()

    def call(provider: str) -> None:
        nonlocal inside, peak
        with limiter.slot(provider):
            with lock:
                inside += 1
                peak = max(peak, inside)
            gate.wait(0.05)
            with lock:
                inside -= 1

    threads = [threading.Thread(target=call, args=(p,)) for p in ("openai", "gemini", "ollama") * 3]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert peak == 2
