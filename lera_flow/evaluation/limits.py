"""Model-call limits and budget shared by every worker process of a run.

The parent creates ``multiprocessing.Manager`` objects once per run (picklable
proxies) and hands them to each worker's initializer: per-provider semaphores,
so ``--max-concurrency N`` bounds the calls in flight across all processes, and
one budget ledger, so ``--budget`` / ``max_calls`` hold for the whole run and
not per process. With ``--jobs 1`` nothing is installed and the router's own
in-process limits and accounting apply.
"""

from __future__ import annotations

from typing import Any, Mapping

from lera_flow.errors import BudgetExceeded
from lera_flow.router.accounting import Accounting
from lera_flow.router.request import Completion

_SHARED: Mapping[str, Any] | None = None
_LEDGER: tuple[Any, Any] | None = None


def install_shared_limits(shared: Mapping[str, Any] | None, ledger: tuple[Any, Any] | None = None) -> None:
    """Called in each worker (and in-process for ``--jobs 1``) before any episode.

    ``ledger`` is ``(manager.dict(calls=0, reserved=0, cost=0.0), manager.Lock())``.
    """
    global _SHARED, _LEDGER
    _SHARED = shared
    _LEDGER = ledger


def new_ledger(manager: Any) -> tuple[Any, Any]:
    return manager.dict(calls=0, reserved=0, cost=0.0), manager.Lock()


def current_limiter(max_concurrency: int) -> Any | None:
    """A ``ConcurrencyLimits`` drawing from the shared semaphores (other providers get
    ``max_concurrency`` per process), or None when none were installed."""
    if _SHARED is None:
        return None
    from lera_flow.router.limits import ConcurrencyLimits

    return ConcurrencyLimits(max_concurrency, shared=_SHARED)


def current_accounting(budget_usd: float | None, max_calls: int | None) -> Accounting | None:
    """Accounting whose budget checks use the run-wide ledger, or None without one."""
    if _LEDGER is None or (budget_usd is None and max_calls is None):
        return None
    return SharedBudgetAccounting(budget_usd, max_calls, *_LEDGER)


class SharedBudgetAccounting(Accounting):
    """Local totals as usual; the budget (calls, known cost) is checked and spent
    in a ledger shared by every worker of the run."""

    def __init__(self, budget_usd: float | None, max_calls: int | None, ledger: Any, lock: Any) -> None:
        super().__init__(None, None)  # the local part never refuses; the ledger does
        self.budget_usd = budget_usd
        self.max_calls = max_calls
        self._ledger = ledger
        self._ledger_lock = lock

    def check_budget(self, *, provider: str, model: str) -> None:
        with self._ledger_lock:
            calls, reserved, cost = (self._ledger["calls"], self._ledger["reserved"],
                                     self._ledger["cost"])
            if self.max_calls is not None and calls + reserved >= self.max_calls:
                raise BudgetExceeded(f"the run's budget of {self.max_calls} model calls is spent",
                                     provider=provider, model=model)
            if self.budget_usd is not None and cost >= self.budget_usd:
                raise BudgetExceeded(
                    f"the run's budget of ${self.budget_usd:.4f} is spent (${cost:.4f} so far)",
                    provider=provider, model=model)
            self._ledger["reserved"] = reserved + 1

    def release(self) -> None:
        with self._ledger_lock:
            self._ledger["reserved"] = max(0, self._ledger["reserved"] - 1)

    def record(self, completion: Completion, *, reserved: bool = False) -> None:
        super().record(completion, reserved=False)
        spent = completion.cost_usd if completion.cost_usd is not None and not completion.cache_hit else 0.0
        if not reserved and not spent:
            return
        with self._ledger_lock:
            if reserved:
                self._ledger["reserved"] = max(0, self._ledger["reserved"] - 1)
                self._ledger["calls"] = self._ledger["calls"] + 1
            if spent:
                self._ledger["cost"] = self._ledger["cost"] + spent
