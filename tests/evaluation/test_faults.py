"""Fault injection: a 20-episode run against a flaky OpenAI-compatible server.

The loopback fake server answers a fixed fraction of calls with 429 +
Retry-After, 500, a hang past the call timeout, a connection reset or
malformed JSON. Every episode must still be recorded exactly once, as a
success or a categorised failure, and the summary must count them. A call
budget stops new calls cleanly.
"""

from __future__ import annotations

import json
import threading
from collections import Counter
from pathlib import Path

import pytest

from lera_flow.agent.records import NOT_TASK_RESULTS
from lera_flow.envs.tabletop.tasks import TASKS
from lera_flow.evaluation.harness import execute_run
from lera_flow.evaluation.run_spec import RunSpec

from tests.fakeserver import FakeReply, ReceivedRequest

pytestmark = pytest.mark.slow
CATEGORIES = {None, "goal_not_reached", "invalid_plan", "provider_error", "budget_exceeded", "replan_limit"}
PLANS = {task.instruction: str(task.plan) for task in TASKS}


class FlakyResponder:
    """Call n: faults on n % 10 in {1, 3, 5, 7, 9}; otherwise the task's ground-truth plan."""

    FAULTS = {
        1: ("429", lambda: FakeReply.rate_limited(0.1)),
        3: ("500", lambda: FakeReply.server_error(500)),
        5: ("timeout", lambda: FakeReply.hang(1.0)),
        7: ("reset", FakeReply.reset),
        9: ("malformed", FakeReply.malformed),
    }

    def __init__(self) -> None:
        self.n = 0
        self.replied = 0
        self.injected: Counter[str] = Counter()
        self._lock = threading.Lock()

    def __call__(self, request: ReceivedRequest) -> FakeReply:
        with self._lock:
            self.n += 1
            n = self.n
        if n % 10 in self.FAULTS:
            name, make = self.FAULTS[n % 10]
            with self._lock:
                self.injected[name] += 1
            return make()
        with self._lock:
            self.replied += 1
        text = request.all_text()
        # the task's own instruction comes after any few-shot examples in the prompt
        found = [(text.rfind(i), p) for i, p in PLANS.items() if i in text]
        plan = max(found)[1] if found else "done()"
        return FakeReply.of(f"The block fell. New plan:\n{plan}")


def episodes(run_dir: Path) -> list[dict]:
    return [json.loads(l) for l in (run_dir / "episodes.jsonl").read_text().splitlines() if l.strip()]


def request(out: Path, url: str, jobs: int, **router) -> RunSpec:  # type: ignore[no-untyped-def]
    settings = {"cache_mode": "off", "api_base": url, "timeout_s": 0.5, "retries": 2,
                "backoff_initial_s": 0.01, "backoff_max_s": 0.05, "max_concurrency": 2, **router}
    return RunSpec(env="tabletop", pipelines=["lera"], models=["openai/fake-vlm"], tasks="all",
                      runs=2, jobs=jobs, out=str(out), progress=False, router=settings)


def test_twenty_episodes_survive_injected_faults(tmp_path, fake_openai, monkeypatch) -> None:
    monkeypatch.setenv("OPENAI_API_KEY", "sk-fake-key-for-loopback")
    responder = FlakyResponder()
    fake_openai.set_default(responder)
    outcome = execute_run(request(tmp_path / "faults", fake_openai.url, jobs=2))
    eps = episodes(outcome.run_dir)
    keys = [(e["task"], e["run"]) for e in eps]
    assert len(keys) == len(set(keys)) == 20  # none lost, none duplicated
    assert all(e["failure"] in CATEGORIES for e in eps)
    assert all(e["success"] == (e["failure"] is None) for e in eps)
    assert set(responder.injected) == {"429", "500", "timeout", "reset", "malformed"}
    (row,) = outcome.summary.rows
    missing = outcome.summary.missing  # provider errors are not task results: Table I leaves them out
    assert row.successes + sum(row.failures.values()) == row.episodes == 20 - sum(missing.values())
    assert row.failures == dict(sorted(Counter(e["failure"] for e in eps if e["failure"]
                                               and e["failure"] not in NOT_TASK_RESULTS).items()))
    assert missing == dict(sorted(Counter(e["failure"] for e in eps if e["failure"] in NOT_TASK_RESULTS).items()))
    assert outcome.summary.complete is (not missing)
    failed_replans = [r for e in eps for r in e["replans"] if r["result"]["failure"]]
    assert all(r["result"]["failure"]["kind"] in {"provider_error", "invalid_plan"} for r in failed_replans)
    print(f"faults injected: {dict(responder.injected)} over {responder.n} calls; "
          f"outcomes: {row.successes} successes, {row.failures}")


def test_a_call_budget_stops_new_calls_cleanly(tmp_path, fake_openai, monkeypatch) -> None:
    monkeypatch.setenv("OPENAI_API_KEY", "sk-fake-key-for-loopback")
    responder = FlakyResponder()
    fake_openai.set_default(responder)
    # a long call timeout: under CPU load a 0.5 s timeout could drop an answered call
    outcome = execute_run(request(tmp_path / "budget", fake_openai.url, jobs=2, max_calls=4, retries=0,
                                  timeout_s=5.0))
    eps = episodes(outcome.run_dir)
    assert len(eps) == 20
    assert responder.replied <= 4  # one budget for the whole run, across both workers
    spent = [r for e in eps for r in e["replans"]
             if r["result"]["failure"] and r["result"]["failure"]["kind"] == "budget_exceeded"]
    assert spent and all(e["failure"] == "budget_exceeded" for e in eps
                         if e["replans"] and e["replans"][-1] in spent)
    (row,) = outcome.summary.rows
    assert "budget_exceeded" not in row.failures and outcome.summary.missing.get("budget_exceeded", 0) >= 1
    assert row.episodes == 20 - sum(outcome.summary.missing.values()) and not outcome.summary.complete
    assert outcome.infrastructure_failures >= 1
