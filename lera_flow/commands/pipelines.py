"""``lera-flow pipelines``: every pipeline on the search path, with where it comes from.

Lists the shipped pipelines and those found through ``--search-path`` and
``LERA_FLOW_PATH`` (a name found twice is listed once: the first one wins, as
when a run loads it), with the description and stages of each.
"""

from __future__ import annotations

import argparse
import json
from typing import Any

from lera_flow import resources
from lera_flow.errors import LeraFlowError
from lera_flow.yaml_source import display_path


def listing(search_path: list[str]) -> list[dict[str, Any]]:
    """One entry per pipeline name: file, description, stages (or the error that stops it loading)."""
    from lera_flow.pipeline.loader import load_pipeline

    shipped = resources.shipped_dir("pipelines").resolve()
    out = []
    for name in resources.available("pipelines", search_path):
        path = resources.find("pipelines", name, search_path)
        assert path is not None  # available() lists only names that find() resolves
        entry: dict[str, Any] = {
            "name": name,
            "file": display_path(path),
            "shipped": path.resolve().parent == shipped,
        }
        try:
            pipeline = load_pipeline(path, search_path=search_path)
        except LeraFlowError as exc:
            entry.update(description="", stages=[], sees_images=False, error=str(exc))
        else:
            entry.update(description=pipeline.spec.description, stages=[s.id for s in pipeline.stages],
                         sees_images=pipeline.uses_image, error=None)
        out.append(entry)
    return out


def render(entries: list[dict[str, Any]]) -> str:
    width = max((len(e["name"]) for e in entries), default=4)
    lines = []
    for e in entries:
        where = "shipped" if e["shipped"] else e["file"]
        if e["error"]:
            lines.append(f"{e['name']:<{width}}  BROKEN ({where}): {e['error']}")
            continue
        stages = " -> ".join(e["stages"])
        image = ", sees the image" if e["sees_images"] else ""
        lines.append(f"{e['name']:<{width}}  {stages}{image}  [{where}]")
        if e["description"]:
            lines.append(f"{'':<{width}}  {e['description']}")
    lines.append(f"{'none':<{width}}  the Oracle: no replanning (a flag value of `run --pipeline`)")
    return "\n".join(lines)


def main(args: argparse.Namespace) -> int:
    entries = listing(list(args.search_path))
    print(json.dumps(entries, indent=2) if args.json else render(entries))
    return 0
