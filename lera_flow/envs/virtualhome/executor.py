"""Execute one script step on the evolving-graph simulator, covering its gaps.

``CheckedExecutor.step(state, action)`` returns ``(StepOutcome, new_state)`` and
never raises for an impossible step. On top of the simulator it checks what the
simulator does not: that each id exists and names an object of the written
class (the simulator looks objects up by id only), and that an open appliance
cannot be switched on. Any exception inside the simulator becomes a failed step.
"""

from __future__ import annotations

from typing import Any

from lera_flow.action_schemas.plan import Action
from lera_flow.envs.base import StepOutcome
from lera_flow.envs.virtualhome.script import ObjectRef, line_from_refs, parse_arg
from lera_flow.envs.virtualhome.simulator import name_equivalence, simulator

NOT_EXECUTED = frozenset({"lookat_short", "lookat_long"})
"""Members of the simulator's ``Action`` enum it has no executor for."""


def supported_actions() -> tuple[str, ...]:
    """Every action the simulator executes, lower case (its ``Action`` enum, aliases included)."""
    members = simulator().scripts.Action.__members__
    return tuple(name.lower() for name in members if name.lower() not in NOT_EXECUTED)


def names_match(written: str, class_name: str) -> bool:
    """True if a script name may refer to a node of ``class_name`` (equivalences both ways)."""
    if written == class_name:
        return True
    eq = name_equivalence()
    return class_name in eq.get(written, ()) or written in eq.get(class_name, ())


class CheckedExecutor:
    """The simulator's ``ScriptExecutor`` behind the wrapper's extra checks."""

    def __init__(self) -> None:
        self._sim = simulator()

    def step(self, state: Any, action: Action) -> tuple[StepOutcome, Any]:
        refs, problem = self._resolve(state, action)
        if problem:
            return StepOutcome(success=False, message=problem), state
        line = line_from_refs(action.name, refs)
        extra = self._extra_check(state, action.name, refs)
        if extra:
            return StepOutcome(success=False, message=f"{extra} (when executing {line!r})"), state
        execution = self._sim.execution
        try:
            script = self._sim.scripts.read_script_from_list_string([line])
            executor = execution.ScriptExecutor(state._graph, name_equivalence())
            executor.info = execution.ExecutionInfo()
            ok, new_state = executor.execute_one_step(script, state, in_place=True)
        except Exception as exc:  # the simulator's own bugs must not end an episode
            return StepOutcome(success=False, message=f"{line} could not be executed: {exc!r}"), state
        if not ok:
            message = executor.info.get_error_string() or f"{line} is not possible here"
            return StepOutcome(success=False, message=message), state
        return StepOutcome(success=True, message=f"{line} succeeded"), new_state

    def _resolve(self, state: Any, action: Action) -> tuple[list[ObjectRef], str]:
        name = action.name.lower()
        if name not in supported_actions():
            return [], f"unknown action {action.name!r} (known: {', '.join(supported_actions())})"
        arity = self._sim.scripts.Action[name.upper()].value[1]
        if len(action.args) != arity:
            return [], f"{name.upper()} takes {arity} object(s), got {len(action.args)}: {action}"
        refs: list[ObjectRef] = []
        for arg in action.args:
            ref = parse_arg(arg)
            if ref is None:
                return [], f"cannot read object {arg!r}; write it as <class> (id)"
            if ref.node_id is None:
                ref, problem = self._by_name(state, ref)
                if problem:
                    return [], problem
            node = state.get_node(ref.node_id)
            if node is None:
                return [], f"there is no object with id {ref.node_id} (in {action})"
            if not names_match(ref.name, node.class_name):
                return [], (
                    f"<{ref.name}> ({ref.node_id}) does not exist: object {ref.node_id} is "
                    f"a {node.class_name}, not a {ref.name}"
                )
            refs.append(ref)
        return refs, ""

    def _by_name(self, state: Any, ref: ObjectRef) -> tuple[ObjectRef, str]:
        nodes = [n for n in state.get_nodes() if names_match(ref.name, n.class_name)]
        if len(nodes) == 1:
            return ObjectRef(ref.name, nodes[0].id), ""
        if not nodes:
            return ref, f"there is no {ref.name} in the scene"
        ids = ", ".join(str(n.id) for n in sorted(nodes, key=lambda n: n.id))
        return ref, f"{ref.name} is ambiguous (ids {ids}); give the id, e.g. <{ref.name}> ({nodes[0].id})"

    def _extra_check(self, state: Any, name: str, refs: list[ObjectRef]) -> str:
        env = self._sim.environment
        if name == "switchon":
            node = state.get_node(refs[0].node_id)
            if env.Property.CAN_OPEN in node.properties and env.State.OPEN in node.states:
                return f"{node} is open; close it before switching it on"
        return ""
