"""``lera-flow envs``: the environments, their ``--env-opt`` options and the ``--agent-opt`` options.

Reads only the environment entries (no simulator is imported).
"""

from __future__ import annotations

import argparse
import json
from typing import Any

from lera_flow.agent.options import AgentOptions
from lera_flow.envs import environment_names, get_entry
from lera_flow.option_assignments import OptionInfo, describe_options


def listing() -> dict[str, Any]:
    """Every environment with its options, plus the agent options, as plain data."""
    envs = []
    for name in environment_names():
        entry = get_entry(name)
        envs.append({
            "name": entry.name,
            "description": entry.description,
            "action_schema": entry.action_schema,
            "runs_per_task": entry.runs_per_task,
            "oracle_policy": entry.oracle_policy,
            "oracle_policy_reason": entry.oracle_policy_reason,
            "options": [o.model_dump(mode="json") for o in describe_options(entry.options)],
        })
    agent = [o.model_dump(mode="json") for o in describe_options(AgentOptions)]
    return {"environments": envs, "agent_options": agent}


def _table(rows: list[OptionInfo], flag: str) -> list[str]:
    if not rows:
        return ["    (no options)"]
    width = max(len(r.name) for r in rows)
    lines = []
    for r in rows:
        default = json.dumps(r.default)
        lines.append(f"    {flag} {r.name:<{width}}  {r.type}, default {default}: {r.description}")
    return lines


def render_listing() -> str:
    lines: list[str] = []
    for name in environment_names():
        entry = get_entry(name)
        lines.append(f"{entry.name}: {entry.description}")
        lines.append(f"    action schema {entry.action_schema}; {entry.runs_per_task} run(s) per task by default; "
                     f"Oracle policy {entry.oracle_policy}")
        if entry.oracle_policy_reason:
            lines.append(f"    (why {entry.oracle_policy}: {entry.oracle_policy_reason})")
        lines += _table(describe_options(entry.options), "--env-opt")
        lines.append("")
    lines.append("agent options (every environment):")
    lines += _table(describe_options(AgentOptions), "--agent-opt")
    return "\n".join(lines)


def main(args: argparse.Namespace) -> int:
    if args.json:
        print(json.dumps(listing(), indent=2))
    else:
        print(render_listing())
    return 0
