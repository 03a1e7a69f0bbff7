"""Goal conditions of VirtualHome tasks, in eai-eval's ``vh_goal`` form, and how they are checked.

A ``TaskGoal`` is one condition: a node state (``{"id": 297, "state": "ON"}``),
an edge (``{"from_id": 65, "relation_type": "HOLDS_RH", "to_id": 1000}``) or a
required action (``{"action": "LOOKAT|WATCH"}``: one of them was executed).
GCR counts each condition once (duplicates in a definition are dropped).
A required action counts as met once such a step has succeeded in the episode.
"""

from __future__ import annotations

from typing import Annotated, Any, Callable, Iterable, Sequence

from pydantic import BeforeValidator, BaseModel, ConfigDict, Field, model_validator

from lera_flow.envs.virtualhome.state_view import StateView


def _yaml_on_off(value: Any) -> Any:
    """YAML 1.1 reads a bare ON/OFF as a boolean; in a VirtualHome name it can only mean the state."""
    if value is True:
        return "ON"
    if value is False:
        return "OFF"
    return value


SimulatorName = Annotated[str, BeforeValidator(_yaml_on_off)]
"""A state or relation name as the simulator spells it (a YAML ``ON``/``OFF`` read as a bool is taken back)."""


class TaskGoal(BaseModel):
    """One goal condition (see the module docstring for the three forms)."""

    model_config = ConfigDict(frozen=True, extra="forbid", populate_by_name=True)

    subject: int | None = Field(None, validation_alias="id", description="node id of a state goal")
    class_name: str | None = Field(None, description="the node's class (informative)")
    state: SimulatorName | None = None
    from_id: int | None = None
    relation_type: SimulatorName | None = None
    to_id: int | None = None
    action: str | None = Field(None, description="required action(s), alternatives joined by '|'")

    @model_validator(mode="after")
    def _one_form(self) -> "TaskGoal":
        forms = [
            self.subject is not None and self.state is not None,
            None not in (self.from_id, self.relation_type, self.to_id),
            self.action is not None,
        ]
        if sum(forms) != 1:
            raise ValueError(
                "a goal is {id, state}, {from_id, relation_type, to_id} or {action}; "
                f"got {self.model_dump(exclude_none=True)}"
            )
        return self

    @property
    def actions(self) -> tuple[str, ...]:
        return tuple(a.strip().lower() for a in (self.action or "").split("|") if a.strip())

    def node_ids(self) -> tuple[int, ...]:
        return tuple(i for i in (self.subject, self.from_id, self.to_id) if i is not None)

    def holds(self, view: StateView, executed: Iterable[str]) -> bool:
        """Whether the condition holds now (``executed``: names of the steps that succeeded)."""
        if self.action is not None:
            done = {name.lower() for name in executed}
            return any(a in done for a in self.actions)
        if self.state is not None:
            node = view.node(self.subject)  # type: ignore[arg-type]
            return node is not None and self.state in node.states
        return view.has_edge(self.from_id, self.relation_type, self.to_id)  # type: ignore[arg-type]

    def describe(self, name_of: Callable[[int], str]) -> str:
        """``computer (417) is ON``, ``character (65) HOLDS_RH mug (1000)``, ``executed LOOKAT or WATCH``
        (``name_of`` gives a node's ``class (id)`` name)."""
        if self.action is not None:
            return "executed " + " or ".join(a.upper() for a in self.actions)
        if self.state is not None:
            return f"{name_of(self.subject)} is {self.state}"  # type: ignore[arg-type]
        return f"{name_of(self.from_id)} {self.relation_type} {name_of(self.to_id)}"  # type: ignore[arg-type]


def goals_from_vh_goal(conditions: Sequence[dict], actions: Sequence[str]) -> tuple[TaskGoal, ...]:
    """eai-eval's ``vh_goal`` (``goal`` conditions and ``actions``) as goals, duplicates dropped."""
    goals = [TaskGoal.model_validate(c) for c in conditions]
    goals += [TaskGoal(action=a) for a in actions]
    unique: dict[tuple, TaskGoal] = {}
    for goal in goals:
        key = (goal.subject, goal.state, goal.from_id, goal.relation_type, goal.to_id, goal.actions)
        unique.setdefault(key, goal)
    return tuple(unique.values())
