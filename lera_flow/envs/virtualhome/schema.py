"""The action schema VirtualHome plans are written in: its name, said here once.

``ENTRY`` names it from ``ACTION_SCHEMA``; the environments that parse plans
themselves (ground-truth plans, repaired plans) take ``action_schema()``, the
loader's cached copy, rather than reading the file again.
"""

from __future__ import annotations

from lera_flow.action_schemas.action_schema import ActionSchema

ACTION_SCHEMA = "virtualhome"


def action_schema() -> ActionSchema:
    """The shipped VirtualHome schema (read and checked once per process, then cached)."""
    from lera_flow.action_schemas.schema_file import load_action_schema

    return load_action_schema(ACTION_SCHEMA)
