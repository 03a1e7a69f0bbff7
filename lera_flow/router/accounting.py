"""Token and cost accounting for a run, and the budget that stops new calls.

``Accounting`` sums every completion (live calls and cache hits separately);
a cost litellm cannot price stays unknown (counted in ``unknown_cost_calls``,
and ``AccountingTotals.cost_usd`` is None), never 0. ``check_budget`` runs
before each live call and raises ``BudgetExceeded`` once the run's budget
(known USD spent, or number of live calls) is used up.
"""

from __future__ import annotations

import threading

from pydantic import BaseModel, ConfigDict

from lera_flow.errors import BudgetExceeded
from lera_flow.router.request import Completion


class ModelTotals(BaseModel):
    model_config = ConfigDict(frozen=True)

    calls: int = 0
    """Provider calls made (cache hits not included; ``reference``/``scripted`` included)."""
    cache_hits: int = 0
    prompt_tokens: int = 0
    completion_tokens: int = 0
    known_cost_usd: float = 0.0
    unknown_cost_calls: int = 0
    """Live calls whose cost is unknown (e.g. a local server litellm cannot price)."""

    @property
    def cost_usd(self) -> float | None:
        """Spent on live calls; None when any live call's cost is unknown."""
        return None if self.unknown_cost_calls else self.known_cost_usd


class AccountingTotals(ModelTotals):
    per_model: dict[str, ModelTotals] = {}


def _add(totals: ModelTotals, completion: Completion) -> ModelTotals:
    if completion.cache_hit:
        return totals.model_copy(update={"cache_hits": totals.cache_hits + 1})
    cost = completion.cost_usd
    return totals.model_copy(
        update={
            "calls": totals.calls + 1,
            "prompt_tokens": totals.prompt_tokens + (completion.prompt_tokens or 0),
            "completion_tokens": totals.completion_tokens + (completion.completion_tokens or 0),
            "known_cost_usd": totals.known_cost_usd + (cost or 0.0),
            "unknown_cost_calls": totals.unknown_cost_calls + (cost is None),
        }
    )


class Accounting:
    """Thread-safe running totals of one router (one run, one process)."""

    def __init__(self, budget_usd: float | None = None, max_calls: int | None = None) -> None:
        self.budget_usd = budget_usd
        self.max_calls = max_calls
        self._lock = threading.Lock()
        self._all = ModelTotals()
        self._per_model: dict[str, ModelTotals] = {}
        self._reserved = 0
        self._budgeted_calls = 0
        """Completed calls of non-local providers (what ``max_calls`` limits)."""

    def check_budget(self, *, provider: str, model: str) -> None:
        """Raise ``BudgetExceeded`` if no new live call may start; else reserve one."""
        with self._lock:
            if self.max_calls is not None and self._budgeted_calls + self._reserved >= self.max_calls:
                raise BudgetExceeded(
                    f"the run's budget of {self.max_calls} model calls is spent",
                    provider=provider,
                    model=model,
                )
            if self.budget_usd is not None and self._all.known_cost_usd >= self.budget_usd:
                raise BudgetExceeded(
                    f"the run's budget of ${self.budget_usd:.4f} is spent "
                    f"(${self._all.known_cost_usd:.4f} so far)",
                    provider=provider,
                    model=model,
                )
            self._reserved += 1

    def release(self) -> None:
        """Give back a reservation whose call failed before it could be counted."""
        with self._lock:
            self._reserved = max(0, self._reserved - 1)

    def record(self, completion: Completion, *, reserved: bool = False) -> None:
        """Add ``completion``; ``reserved`` when ``check_budget`` reserved its call."""
        with self._lock:
            if reserved:
                self._reserved = max(0, self._reserved - 1)
                self._budgeted_calls += 1
            self._all = _add(self._all, completion)
            key = completion.model
            self._per_model[key] = _add(self._per_model.get(key, ModelTotals()), completion)

    def totals(self) -> AccountingTotals:
        with self._lock:
            return AccountingTotals(**self._all.model_dump(), per_model=dict(self._per_model))
