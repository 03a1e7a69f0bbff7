"""The privileged hints the ``reference`` replanner reads: a correct plan from the true state, facts, the truth.

Built from a ``World`` only when a privileged provider asks (never shown to a
real model). The search over moves is ``planner``; this module turns its moves
into actions and the true state into short sentences.
"""

from __future__ import annotations

import math

from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.envs.base import StepOutcome
from lera_flow.envs.tabletop.planner import TABLE, Move, SymbolicState, plan_moves
from lera_flow.envs.tabletop.scene import kind_of
from lera_flow.envs.tabletop.world import World
from lera_flow.messages import ReferenceHints

STALE_DISTANCE = 0.01
"""A belief this far from the true position counts as stale (for the reference hints' facts)."""


def reference_hints(
    world: World, failed_action: Action | None, last: tuple[Action, StepOutcome] | None, remaining_plan: Plan
) -> ReferenceHints:
    """The hints for a replan after ``failed_action``; ``last`` is the last executed action and its outcome."""
    spec = world.spec
    state = world.symbolic_state()
    blocks = [o for o in spec.objects if kind_of(o) == "block"]
    bowls = [o for o in spec.objects if kind_of(o) == "bowl"]
    moves = plan_moves(state, spec.goals, blocks, bowls)
    # no plan can exist only for states the protocol never reaches (e.g. a block off the table)
    plan = moves_to_plan(moves) if moves is not None else list(remaining_plan)
    return ReferenceHints(
        plan=tuple(_render_action(a) for a in plan),
        facts=facts(world, state),
        failure=failure_of(failed_action, last),
    )


def failure_of(failed_action: Action | None, last: tuple[Action, StepOutcome] | None) -> str:
    """What really happened to ``failed_action`` (the last executed action, normally)."""
    if failed_action is None or last is None or last[0] != failed_action:
        return ""
    outcome = last[1]
    if outcome.success:  # reported as failed, but it worked
        return f"{failed_action} actually succeeded ({outcome.message})"
    return outcome.message


def moves_to_plan(moves: list[Move]) -> list[Action]:
    """Each move as locate, pick, locate, place: every pose is located right before it is used."""
    actions: list[Action] = []
    for move in moves:
        if not move.already_held:
            actions += [Action.of("locate", move.obj), Action.of("pick", move.obj)]
        actions += [Action.of("locate", move.target), Action.of("place", move.target)]
    actions.append(Action.of("done"))
    return actions


def facts(world: World, state: SymbolicState) -> tuple[str, ...]:
    """The true state in sentences, and which beliefs are stale."""
    out = [f"the gripper holds the {state.held}" if state.held else "the gripper is empty"]
    for block, support in state.supports.items():
        if support == TABLE:
            out.append(f"the {block} is on the table")
        elif kind_of(support) == "bowl":
            out.append(f"the {block} is in the {support}")
        else:
            out.append(f"the {block} is on the {support}")
    for name in world.spec.objects:
        if math.dist(world.believed[name].position, world.position(name)) > STALE_DISTANCE:
            out.append(f"the {name} has moved since it was last located")
    return tuple(out)


def _render_action(action: Action) -> str:
    try:
        from lera_flow.action_schemas.render import render_action
    except ImportError:  # the schemas package may not provide it yet
        return str(action)
    return render_action(action)
