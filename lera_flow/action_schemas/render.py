"""Plans as text in the Replan stage's canonical output format.

The canonical format is one line, a bracketed list of calls with
single-quoted arguments: ``[locate('cyan block'), pick('cyan block'), done()]``.
Backslashes and single-quote characters (``'``, ``‘``, ``’``) inside a name
are backslash-escaped, so ``parse_plan(render_plan(p), schema, objects) == p``
for every valid plan. Reading model text is ``lera_flow.action_schemas.parser``.
"""

from __future__ import annotations

from lera_flow.action_schemas.plan import Action, Plan

_ESCAPED = ("\\", "'", "\u2018", "\u2019")


def render_arg(value: str) -> str:
    """One argument, single-quoted and escaped: ``'cyan block'``."""
    out = value
    for ch in _ESCAPED:
        out = out.replace(ch, "\\" + ch)
    return f"'{out}'"


def render_action(action: Action) -> str:
    """``pick('cyan block')``; ``done()`` for an action without arguments."""
    return f"{action.name}({', '.join(render_arg(a) for a in action.args)})"


def render_plan(plan: Plan) -> str:
    """``[locate('cyan block'), pick('cyan block'), done()]`` (``[]`` for an empty plan)."""
    return "[" + ", ".join(render_action(a) for a in plan.actions) + "]"
