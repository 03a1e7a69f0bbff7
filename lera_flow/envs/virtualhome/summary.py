"""The text ``lera-flow tasks --env virtualhome`` prints: counts per kind, then each episode.

For the ChaOS suite: task type x variant/change kind; for the EAI suite and
task files: category x change kind. Reads task data only; no simulator.
"""

from __future__ import annotations

import collections
from typing import Sequence

from lera_flow.envs.virtualhome.chaos_dataset import ChaosDataset
from lera_flow.envs.virtualhome.graph_tasks import GraphTask


def count_table(dataset: ChaosDataset) -> list[tuple[str, str, int]]:
    """(task type, variant or change kind, episodes), in a stable order."""
    counts: collections.Counter[tuple[str, str]] = collections.Counter()
    for e in dataset.episodes:
        counts[(e.task_type, e.change_kind or "original")] += 1
    order = ["original", "appliance_on", "unplugged", "inside_closed_container"]
    return [
        (t, k, counts[(t, k)])
        for t in ("heat", "fridge", "dishwasher")
        for k in order
        if counts[(t, k)]
    ]


def summary_text(dataset: ChaosDataset) -> str:
    bases = len({e.base_task for e in dataset.episodes})
    lines = [
        f"VirtualHome-ChaOS {dataset.version}: {len(dataset.episodes)} episodes "
        f"({bases} base tasks x original/changed), seed {dataset.seed}, source {dataset.source.get('package', '?')}",
        "One run per episode (run 0). Per-task tables group episodes by task type (family).",
        "",
        f"{'task type':<11} {'variant / change kind':<24} {'episodes':>8}",
    ]
    for task_type, kind, n in count_table(dataset):
        lines.append(f"{task_type:<11} {kind:<24} {n:>8}")
    lines.append("")
    names = {n.id: f"{n.class_name} ({n.id})" for n in dataset.scene.nodes}
    lines.append(f"{'id':>4}  {'type':<10} {'change':<24} {'fails at':<9} {'start':<24} instruction")
    for e in dataset.episodes:
        fails = f"step {e.expected_failure.step + 1}" if e.expected_failure else "-"
        start = names.get(e.start_surface, str(e.start_surface))
        if e.closed_container_id is not None:
            start = "in " + names.get(e.closed_container_id, str(e.closed_container_id))
        lines.append(
            f"{e.episode_id:>4}  {e.task_type:<10} {e.change_kind or 'original':<24} {fails:<9} "
            f"{start:<24} {e.instruction}"
        )
    return "\n".join(lines)


def graph_count_table(tasks: Sequence[GraphTask]) -> list[tuple[str, dict[str, int]]]:
    """Per family (category): episodes per variant kind (``original`` and each change kind)."""
    table: dict[str, collections.Counter[str]] = {}
    for task in tasks:
        kind = task.info.get("change_kind") or "original"
        table.setdefault(task.family, collections.Counter())[kind] += 1
    return [(family, dict(counts)) for family, counts in table.items()]


def graph_summary_text(label: str, tasks: Sequence[GraphTask], kinds: Sequence[str] = ()) -> str:
    """Counts per family and change kind, then one line per task (``lera-flow tasks``)."""
    columns = ["original", *kinds]
    table = graph_count_table(tasks)
    for _, counts in table:
        columns += [k for k in counts if k not in columns]
    width = max([len("category")] + [len(f) for f, _ in table])
    changed = sum(1 for t in tasks if t.info.get("change_kind"))
    lines = [
        f"{label}: {len(tasks)} episodes ({len(tasks) - changed} unchanged, {changed} ChaOS variants) "
        f"in {len(table)} categories. One run per episode (run 0).",
        "",
        f"{'category':<{width}} " + " ".join(f"{c:>{max(len(c), 4)}}" for c in columns) + f" {'all':>5}",
    ]
    totals: collections.Counter[str] = collections.Counter()
    for family, counts in table:
        totals.update(counts)
        cells = " ".join(f"{counts.get(c, 0):>{max(len(c), 4)}}" for c in columns)
        lines.append(f"{family:<{width}} {cells} {sum(counts.values()):>5}")
    cells = " ".join(f"{totals.get(c, 0):>{max(len(c), 4)}}" for c in columns)
    lines.append(f"{'all':<{width}} {cells} {sum(totals.values()):>5}")
    lines.append("")
    lines.append(f"{'id':>4}  {'category':<{width}} {'program':<8} {'change':<24} {'fails at':<9} instruction")
    for task in tasks:
        step = task.info.get("expected_failure_step")
        fails = f"step {step + 1}" if step is not None else "-"
        program = str(task.info.get("program_id", "-"))
        instruction = " ".join(task.instruction.split())
        if len(instruction) > 70:
            instruction = instruction[:69] + "…"
        lines.append(
            f"{task.task_id:>4}  {task.family:<{width}} {program:<8} {task.info.get('change_kind') or 'original':<24} "
            f"{fails:<9} {instruction}"
        )
    return "\n".join(lines)
