"""``lera-flow schema [pipeline|stage|action-schema]``: JSON Schema for editors.

The schema comes from the pydantic models (``PipelineSpec``, ``StageSpec``,
the action schema model), never written by hand; point an editor's YAML
language server at the output to get completion and checks.
"""

from __future__ import annotations

import argparse
import json
from typing import Any

from pydantic import BaseModel

_TITLES = {
    "pipeline": "lera-flow pipeline",
    "stage": "lera-flow stage spec",
    "action-schema": "lera-flow action schema",
}


def model_for(kind: str) -> type[BaseModel]:
    if kind == "pipeline":
        from lera_flow.pipeline.pipeline_spec import PipelineSpec

        return PipelineSpec
    if kind == "stage":
        from lera_flow.stages.stage_spec import StageSpec

        return StageSpec
    from lera_flow.action_schemas import action_schema

    return action_schema.ActionSchemaFields


def json_schema(kind: str) -> dict[str, Any]:
    """The JSON Schema of a ``kind`` file, as written (fields set by the loader left out)."""
    model = model_for(kind)
    schema = model.model_json_schema()
    for name, field in model.model_fields.items():
        if field.exclude:
            schema.get("properties", {}).pop(name, None)
    return {"$schema": "https://json-schema.org/draft/2020-12/schema", "title": _TITLES[kind], **{
        k: v for k, v in schema.items() if k != "title"
    }}


def main(args: argparse.Namespace) -> int:
    print(json.dumps(json_schema(args.kind), indent=2, sort_keys=False))
    return 0
