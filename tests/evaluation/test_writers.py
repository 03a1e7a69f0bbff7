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


def test_categories_without_a_replan_are_n_a_in_srep_and_zero_in_the_official_column() -> None:
    from lera_flow.evaluation.metrics import macro_metrics, task_metrics
    from lera_flow.evaluation.summary import RowSummary, RunSummary, TaskRow
    from lera_flow.evaluation.writers import SREP_LINE, render_markdown
    from tests.evaluation.test_metrics import Ep

    eps = [Ep(1, True, 1, 1, 1, family="fridge", replans_resolved=1), Ep(2, True, 1, 1, 0, family="fridge"),
           Ep(3, True, 1, 1, 0, family="heat"), Ep(4, True, 1, 1, 0, family="heat")]
    row = RowSummary(pipeline="lera", model="reference", agent_label="lera", model_label="reference", episodes=4,
                     successes=4, metrics=macro_metrics(eps), failures={}, usage=Usage(),
                     tasks=[TaskRow(task=t, metrics=m) for t, m in task_metrics(eps).items()])
    summary = RunSummary(expected_episodes=4, episodes=4, complete=True, rows=[row])
    table = table_one(summary).splitlines()
    assert table[0] == "| Agent | Model | Episodes | SR ↑ | GCR ↑ | SRep ↑ | SRep (code) ↑ | SRep (paper) ↑ |"
    cells = [c.strip() for c in table[2].split("|")[1:-1]]
    assert cells[3].startswith("100.00") and cells[5].startswith("100.00") and cells[6].startswith("50.00")
    markdown = render_markdown(summary)
    assert f"{table[-1]}\n\n{SREP_LINE}\n" in markdown and "counts them as 0" in SREP_LINE
    assert "| fridge | 2 | 100.00 | 100.00 | 100.00 | 100.00 | 100.00 |" in markdown
    assert "| heat | 2 | 100.00 | 100.00 | n/a | - | - |" in markdown
    rows = list(csv.DictReader(io.StringIO(render_csv(summary))))
    assert rows[0]["SRep_replanned"] == "100.0" and rows[0]["SRep"] == "50.0" and rows[2]["SRep_replanned"] == ""
