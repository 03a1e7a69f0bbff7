"""The object names a VirtualHome plan may use, for the plan parser.

Canonical names are ``class (id)`` (``microwave (297)``). ``object_names`` (a
ChaOS episode) and ``graph_names`` hold every node of the graph and add the
everyday alias ``fridge (289)`` and unique bare class names;
``name_table`` maps every surface name to its canonical names (several =
ambiguous), the mapping form ``lera_flow.action_schemas.parser.parse_plan`` accepts.
"""

from __future__ import annotations

import collections
from typing import Iterable

from lera_flow.envs.virtualhome.chaos_dataset import Episode, SceneGraph
from lera_flow.envs.virtualhome.script import canonical_name

EVERYDAY_NAMES = {"freezer": "fridge"}
"""Class names the instructions call otherwise."""
_CLASS_OF_EVERYDAY = {v: k for k, v in EVERYDAY_NAMES.items()}


def object_names(scene: SceneGraph, episode: Episode) -> tuple[str, ...]:
    """Every node of a ChaOS episode's scene (the base scene and the episode's own), plus short forms."""
    nodes = list(scene.nodes) + list(episode.changes.add_nodes)
    return graph_names((n.class_name, n.id) for n in nodes)


def graph_names(nodes: Iterable[tuple[str, int]]) -> tuple[str, ...]:
    """Every node of a graph, given as (class name, id), plus the short forms."""
    return _with_short_forms(sorted(nodes, key=lambda n: n[1]))


def _with_short_forms(nodes: list[tuple[str, int]]) -> tuple[str, ...]:
    names = [canonical_name(c, i) for c, i in nodes]
    counts = collections.Counter(c for c, _ in nodes)
    for class_name, node_id in nodes:
        everyday = EVERYDAY_NAMES.get(class_name)
        if everyday:
            names.append(canonical_name(everyday, node_id))
        if counts[class_name] == 1:
            names.append(class_name)
            if everyday:
                names.append(everyday)
    return tuple(dict.fromkeys(names))


def name_table(names: tuple[str, ...]) -> dict[str, list[str]]:
    """Surface name -> canonical names: ``microwave`` -> [``microwave (297)``],
    ``fridge (289)`` -> [``freezer (289)``], ``chair`` -> all chairs (ambiguous)."""
    table: dict[str, dict[str, None]] = {}  # ordered sets: linear in the nodes of one class
    known = set(names)
    for name in names:
        if not name.endswith(")"):
            continue
        class_name, _, rest = name.partition(" (")
        real_class = _CLASS_OF_EVERYDAY.get(class_name, class_name)
        canonical = canonical_name(real_class, int(rest[:-1]))
        if canonical not in known:  # a node whose class really is the everyday name
            real_class, canonical = class_name, name
        for surface in dict.fromkeys((name, class_name, real_class)):
            table.setdefault(surface, {})[canonical] = None
    return {surface: list(targets) for surface, targets in table.items()}
