"""Run-wide budget ledger shared by worker processes (here: two accountings, one ledger)."""

from __future__ import annotations

import threading

import pytest

from lera_flow.errors import BudgetExceeded
from lera_flow.evaluation import limits
from lera_flow.evaluation.limits import SharedBudgetAccounting
from lera_flow.router.request import Completion


def completion(cost: float | None = 0.01, hit: bool = False) -> Completion:
    return Completion(text="x", provider="openai", model="openai/m", cost_usd=cost, cache_hit=hit)


def test_call_budget_is_shared_between_accountings() -> None:
    ledger, lock = {"calls": 0, "reserved": 0, "cost": 0.0}, threading.Lock()
    a = SharedBudgetAccounting(None, 3, ledger, lock)
    b = SharedBudgetAccounting(None, 3, ledger, lock)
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
    ledger, lock = {"calls": 0, "reserved": 0, "cost": 0.0}, threading.Lock()
    a = SharedBudgetAccounting(0.02, None, ledger, lock)
    b = SharedBudgetAccounting(0.02, None, ledger, lock)
    a.check_budget(provider="openai", model="m")
    a.record(completion(0.015), reserved=True)
    b.record(completion(0.5, hit=True))  # a cache hit costs nothing now
    b.record(completion(None), reserved=False)  # unknown cost: cannot be counted
    b.check_budget(provider="openai", model="m")
    b.record(completion(0.01), reserved=True)
    with pytest.raises(BudgetExceeded, match=r"\$0\.0200"):
        a.check_budget(provider="openai", model="m")


def test_nothing_shared_without_a_pool(monkeypatch) -> None:
    monkeypatch.setattr(limits, "_SHARED", None)
    monkeypatch.setattr(limits, "_LEDGER", None)
    assert limits.current_limiter(4) is None
    assert limits.current_accounting(1.0, None) is None
