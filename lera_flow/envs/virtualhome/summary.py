"""The text ``lera-flow tasks --env virtualhome`` prints: dataset counts and episodes.

Counts per task type x variant/change kind first (what the issue's closing note
asks for), then one line per episode. Reads the dataset only; no simulator.
"""

from __future__ import annotations

import collections

from lera_flow.envs.virtualhome.dataset import ChaosDataset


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
