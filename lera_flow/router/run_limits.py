"""Limits one run shares across its worker processes or machines: calls in flight and the budget.

``RunLimits`` holds one semaphore for every remote model call of the run (so
``--max-concurrency N`` is the number of calls in flight across the whole run,
whatever ``--jobs`` is) and one budget ``Ledger`` (calls and known cost). The
local version is made of ``multiprocessing`` primitives, handed to each worker
when it starts: no manager process. The Ray executor supplies the same two
parts backed by one actor. A router gets them through ``limiter()`` and
``accounting()``.
"""

from __future__ import annotations

from typing import Any, Protocol

from lera_flow.errors import BudgetExceeded
from lera_flow.router.accounting import Accounting
from lera_flow.router.provider_limits import ConcurrencyLimits, SemaphoreLike
from lera_flow.router.request import Completion


class Ledger(Protocol):
    """The run's budget counters, wherever they live."""

    def reserve(self, max_calls: int | None, budget_usd: float | None, provider: str, model: str) -> None:
        """Reserve one call or raise ``BudgetExceeded``."""

    def release(self) -> None:
        """Give back a reservation whose call failed before it was counted."""

    def spend(self, reserved: bool, cost_usd: float) -> None:
        """Count a finished call (turning its reservation into a call) and its known cost."""


def budget_error(max_calls: int | None, budget_usd: float | None, calls: int, reserved: int, cost: float,
                 provider: str, model: str) -> BudgetExceeded | None:
    """The ``BudgetExceeded`` a new call would hit, or None when it may start."""
    if max_calls is not None and calls + reserved >= max_calls:
        return BudgetExceeded(f"the run's budget of {max_calls} model calls is spent", provider=provider, model=model)
    if budget_usd is not None and cost >= budget_usd:
        return BudgetExceeded(f"the run's budget of ${budget_usd:.4f} is spent (${cost:.4f} so far)",
                              provider=provider, model=model)
    return None


class ProcessLedger:
    """A ``Ledger`` in shared memory (``multiprocessing`` values under one lock)."""

    def __init__(self, ctx: Any) -> None:
        self._lock = ctx.Lock()
        self._calls = ctx.Value("q", 0, lock=False)
        self._reserved = ctx.Value("q", 0, lock=False)
        self._cost = ctx.Value("d", 0.0, lock=False)

    def reserve(self, max_calls: int | None, budget_usd: float | None, provider: str, model: str) -> None:
        with self._lock:
            error = budget_error(max_calls, budget_usd, self._calls.value, self._reserved.value,
                                 self._cost.value, provider, model)
            if error is not None:
                raise error
            self._reserved.value += 1

    def release(self) -> None:
        with self._lock:
            self._reserved.value = max(0, self._reserved.value - 1)

    def spend(self, reserved: bool, cost_usd: float) -> None:
        with self._lock:
            if reserved:
                self._reserved.value = max(0, self._reserved.value - 1)
                self._calls.value += 1
            self._cost.value += cost_usd

    @property
    def calls(self) -> int:
        return int(self._calls.value)


class SharedBudgetAccounting(Accounting):
    """Local totals as usual; the budget is checked and spent in the run's ``Ledger``."""

    def __init__(self, budget_usd: float | None, max_calls: int | None, ledger: Ledger) -> None:
        super().__init__(None, None)  # the local part never refuses; the ledger does
        self.budget_usd = budget_usd
        self.max_calls = max_calls
        self._ledger = ledger

    def check_budget(self, *, provider: str, model: str) -> None:
        self._ledger.reserve(self.max_calls, self.budget_usd, provider, model)

    def release(self) -> None:
        self._ledger.release()

    def record(self, completion: Completion, *, reserved: bool = False) -> None:
        super().record(completion, reserved=False)
        spent = completion.cost_usd if completion.cost_usd is not None and not completion.cache_hit else 0.0
        if reserved or spent:
            self._ledger.spend(reserved, spent)


class RunLimits:
    """The run-wide semaphore and ledger (see the module docstring)."""

    def __init__(self, max_concurrency: int, budget_usd: float | None, max_calls: int | None,
                 *, semaphore: SemaphoreLike, ledger: Ledger) -> None:
        self.max_concurrency = max_concurrency
        self.budget_usd = budget_usd
        self.max_calls = max_calls
        self.semaphore = semaphore
        self.ledger = ledger

    @classmethod
    def for_processes(cls, ctx: Any, max_concurrency: int, budget_usd: float | None,
                      max_calls: int | None) -> "RunLimits":
        """Limits shared by this process and the workers it starts from ``ctx``."""
        return cls(max_concurrency, budget_usd, max_calls,
                   semaphore=ctx.BoundedSemaphore(max_concurrency), ledger=ProcessLedger(ctx))

    def limiter(self) -> ConcurrencyLimits:
        return ConcurrencyLimits(self.max_concurrency, shared={"*": self.semaphore})

    def accounting(self) -> Accounting:
        return SharedBudgetAccounting(self.budget_usd, self.max_calls, self.ledger)
