"""Summary files: Table-I text, CSV rows, unknown tokens/costs shown as unknown."""

from __future__ import annotations

import csv
import io

from lera_flow.evaluation.summary import Usage
from lera_flow.evaluation.writers import fmt_cost, fmt_tokens, render_csv, table_one
from lera_flow.evaluation.harness import execute_run

from tests.evaluation import fake_world


def test_unknown_is_never_zero() -> None:
    assert fmt_cost(Usage(model_calls=3, cost_usd=None, cost_unknown_calls=3)) == "unknown"
    assert fmt_cost(Usage(model_calls=3, cost_usd=0.5, cost_unknown_calls=1)) == "$0.5000 (+1 calls unknown)"
    assert fmt_cost(Usage()) == "$0"
    assert fmt_tokens(Usage(model_calls=2, tokens_unknown_calls=2)) == "unknown"
    assert fmt_tokens(Usage(model_calls=2, prompt_tokens=10, completion_tokens=5)) == "15"


def test_csv_has_a_macro_row_and_one_row_per_task(tmp_path, monkeypatch) -> None:
    fake_world.install(monkeypatch)
    outcome = execute_run(fake_world.spec(tmp_path / "r", pipelines=["none", "good"], runs=3))
    rows = list(csv.DictReader(io.StringIO(render_csv(outcome.summary))))
    assert [(r["pipeline"], r["task"]) for r in rows] == [
        ("none", "macro"), ("none", "1"), ("none", "2"), ("none", "3"),
        ("good", "macro"), ("good", "1"), ("good", "2"), ("good", "3")]
    assert rows[4]["SR"] == "100.0" and rows[4]["cost_usd"] == "0.0"
    text = table_one(outcome.summary)
    assert text.splitlines()[2].startswith("| Oracle (no replanning) | - | 9 |")
    assert (tmp_path / "r" / "summary.csv").read_text() == render_csv(outcome.summary)
