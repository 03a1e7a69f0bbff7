"""Tasks that each bring their own scene graph, and the sources they come from.

A ``GraphTask`` is one episode: instruction, plan text, goals (``TaskGoal``),
the key of its graph in its source and the ``GraphChanges`` a ChaOS variant
makes to it. A ``TaskSource`` (the EAI suite, a user's task file) lists its
tasks and hands out graphs as VirtualHome writes them (``nodes``/``edges``
dicts). ``GraphTasksEnv`` runs them; nothing here imports the simulator.
"""

from __future__ import annotations

from typing import Any, Protocol

from pydantic import BaseModel, ConfigDict

from lera_flow.envs.virtualhome.chaos_dataset import GraphChanges
from lera_flow.envs.virtualhome.goals import TaskGoal


class GraphTask(BaseModel):
    """One task on its own graph (see the module docstring)."""

    model_config = ConfigDict(frozen=True)

    task_id: int
    family: str
    instruction: str
    plan: str
    """Plan text the schema's parser reads (VirtualHome script lines as shipped, or calls)."""
    goals: tuple[TaskGoal, ...]
    graph: str
    """Key of the task's start graph in its source (an EAI program id, a task file entry)."""
    changes: GraphChanges = GraphChanges()
    info: dict[str, Any] = {}


class TaskSource(Protocol):
    label: str
    """How messages and listings name the source."""

    def tasks(self) -> tuple[GraphTask, ...]: ...

    def graph(self, key: str) -> dict[str, Any]:
        """The graph (``nodes``, ``edges``) as VirtualHome writes it; the caller must not change it."""
        ...

    def nodes(self, key: str) -> list[dict[str, Any]]:
        """The graph's nodes only (cheaper where the source can read them alone)."""
        ...
