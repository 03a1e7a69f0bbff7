"""``describe_tasks()``: the counts per task type and change kind, and one line per episode."""

from __future__ import annotations

import re

from lera_flow.envs.virtualhome import describe_tasks
from lera_flow.envs.virtualhome.chaos_dataset import load_dataset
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


def test_the_eai_suite_is_listed_by_category_and_change_kind() -> None:
    from lera_flow.envs.virtualhome.eai_tasks import EaiSource, load_variants
    from lera_flow.envs.virtualhome.options import VirtualHomeOptions

    text = describe_tasks(VirtualHomeOptions(suite="eai"))
    tasks = EaiSource().tasks()
    assert f"{len(tasks)} episodes (337 unchanged, {len(load_variants().variants)} ChaOS variants) in 26 categories" in text
    header = next(line for line in text.splitlines() if line.startswith("category"))
    assert header.split() == ["category", "original", "closed", "switched_on", "unplugged",
                              "inside_closed_container", "moved", "all"]
    row = next(line for line in text.splitlines() if line.startswith("Wash dishes with dishwasher "))
    counts = [int(n) for n in row.split()[-7:]]
    family = [t for t in tasks if t.family == "Wash dishes with dishwasher"]
    assert counts[-1] == len(family) and counts[0] == sum(1 for t in family if t.info["variant"] == "original")
    assert sum(1 for line in text.splitlines() if re.match(r"\s*\d+  ", line)) == len(tasks)


def test_a_task_file_is_listed_from_its_tasks() -> None:
    from pathlib import Path

    from lera_flow.envs.virtualhome.options import VirtualHomeOptions

    example = Path(__file__).resolve().parents[3] / "docs" / "examples" / "virtualhome_tasks.yaml"
    text = describe_tasks(VirtualHomeOptions(dataset=str(example)))
    assert "2 episodes (2 unchanged, 0 ChaOS variants) in 2 categories" in text
    assert "Heat the apple in the microwave." in text
