"""``describe_tasks()``: the counts per task type and change kind, and one line per episode."""

from __future__ import annotations

from lera_flow.envs.virtualhome import describe_tasks
from lera_flow.envs.virtualhome.dataset import load_dataset
from lera_flow.envs.virtualhome.summary import count_table


def test_counts_add_up() -> None:
    ds = load_dataset()
    table = count_table(ds)
    assert sum(n for _, _, n in table) == len(ds.episodes)
    originals = sum(n for _, kind, n in table if kind == "original")
    assert originals * 2 == len(ds.episodes)


def test_describe_tasks_lists_every_episode() -> None:
    text = describe_tasks()
    ds = load_dataset()
    assert f"{len(ds.episodes)} episodes" in text
    assert "heat        appliance_on" in text
    assert sum(1 for line in text.splitlines() if line.strip().endswith(("microwave.", "fridge.", "dishwasher."))) == len(ds.episodes)
