"""The action schema of a remote environment: the one its server sent, never a file of the client.

``served_schema(info, url)`` checks ``EnvInfo.action_schema_yaml`` exactly as a
schema file is checked (``schemas.schema_file.parse_action_schema``). A server
that sends only a name (before the schema travelled in the protocol) gets the
schema built into lera-flow under that name, with a one-line deprecation note,
and any other name is refused: the client's search path is never read.
"""

from __future__ import annotations

import sys

from lera_flow.action_schemas.action_schema import ActionSchema
from lera_flow.envs.remote.protocol import EnvInfo
from lera_flow.errors import ActionSchemaError, RemoteEnvError

ORIGIN = "action_schema_yaml"
"""How messages name the text the server sent (the field of ``EnvInfo``)."""
_NOTED: set[str] = set()
"""Servers already told about (one note per server and process)."""


def served_schema(info: EnvInfo, url: str) -> ActionSchema:
    """The action schema of the server at ``url`` that described itself as ``info``."""
    from lera_flow.action_schemas.schema_file import parse_action_schema

    if info.action_schema_yaml is None:
        return _built_in(info.action_schema, url)
    try:
        schema = parse_action_schema(info.action_schema_yaml, ORIGIN)
    except ActionSchemaError as exc:
        raise RemoteEnvError(f"GET /v1/env: the action schema it sent is wrong: {_one_line(str(exc))}",
                             url=url) from None
    if schema.name != info.action_schema:
        raise RemoteEnvError(f"GET /v1/env: it names its action schema {info.action_schema!r}, but the schema "
                             f"it sent is called {schema.name!r}; the two must agree", url=url)
    return schema


def _built_in(name: str, url: str) -> ActionSchema:
    """The schema shipped with lera-flow as ``name`` (an old server's only way to say it)."""
    from lera_flow import resources
    from lera_flow.action_schemas.schema_file import load_action_schema

    shipped = resources.shipped_dir("action_schemas")
    built_in = sorted(p.stem for p in shipped.glob("*.yaml"))
    if name not in built_in:
        raise RemoteEnvError(
            f"GET /v1/env: it names its action schema {name!r} without sending it (no action_schema_yaml), "
            f"and lera-flow has no built-in schema of that name (built in: {', '.join(built_in)}); the server "
            "must send the schema itself (docs/remote-env.md)", url=url)
    if url not in _NOTED:
        _NOTED.add(url)
        print(f"lera-flow: note: remote environment {url} sent only the name of its action schema; using the "
              f"built-in {name!r}. Servers should send the schema itself (action_schema_yaml); "
              "name-only servers are deprecated", file=sys.stderr)
    return load_action_schema(shipped / f"{name}.yaml")


def _one_line(text: str) -> str:
    return " ".join(text.split())
