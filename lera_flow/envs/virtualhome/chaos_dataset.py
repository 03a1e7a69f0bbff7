"""The VirtualHome-ChaOS data file: its pydantic models and the cached loader.

The file ships with the package (``data/chaos_v1.json``) and holds the base
scene graph (TrimmedTestScene1 plus a dishwasher) and every episode: initial
graph changes, instruction, ground-truth script, goal conditions, change kind
and the step at which the original plan is expected to fail. It is written by
``lera_flow.envs.virtualhome.datagen.chaos``; this module only reads it.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict

from lera_flow.errors import SimulationError

DATASET_VERSION = "chaos_v1"
DATA_DIR = Path(__file__).resolve().parent / "data"
DATASET_PATH = DATA_DIR / f"{DATASET_VERSION}.json"

TaskType = Literal["heat", "fridge", "dishwasher"]
Variant = Literal["original", "changed"]
ChangeKind = Literal["appliance_on", "unplugged", "inside_closed_container"]

Edge = tuple[int, str, int]
"""(from_id, relation, to_id), relation as the simulator's ``Relation`` name."""


class _Frozen(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class NodeSpec(_Frozen):
    """One graph node in the simulator's vocabulary (properties/states are enum names)."""

    id: int
    class_name: str
    category: str
    properties: tuple[str, ...]
    states: tuple[str, ...]


class SceneGraph(_Frozen):
    nodes: tuple[NodeSpec, ...]
    edges: tuple[Edge, ...]


class StateChange(_Frozen):
    """Replace the states of node ``node`` with ``states``."""

    node: int
    states: tuple[str, ...]


class GraphChanges(_Frozen):
    """Edits applied to the base scene when an episode starts."""

    add_nodes: tuple[NodeSpec, ...] = ()
    add_edges: tuple[Edge, ...] = ()
    remove_edges: tuple[Edge, ...] = ()
    set_states: tuple[StateChange, ...] = ()


class GoalCondition(_Frozen):
    """Either an edge (``subject relation target``) or a state (``subject is state``)."""

    subject: int
    relation: str | None = None
    target: int | None = None
    state: str | None = None


class ExpectedFailure(_Frozen):
    """Where the original plan fails in a changed episode."""

    step: int
    """0-based index into the plan."""
    action: str
    message: str
    """A substring of the simulator's failure message."""


class Episode(_Frozen):
    episode_id: int
    """The ``Task.task_id`` (1-based)."""
    base_task: int
    """Index of the base task; its original and changed episodes share it."""
    task_type: TaskType
    variant: Variant
    change_kind: ChangeKind | None
    instruction: str
    object_id: int
    container_id: int
    """The goal container (microwave, fridge or dishwasher)."""
    start_surface: int
    """The surface the object starts on in the original episode."""
    closed_container_id: int | None = None
    """For ``inside_closed_container``: where the object is shut in."""
    changes: GraphChanges
    plan: tuple[str, ...]
    """Ground-truth script lines, e.g. ``[OPEN] <microwave> (297)``."""
    goals: tuple[GoalCondition, ...]
    expected_failure: ExpectedFailure | None = None
    seed: int


class ChaosDataset(_Frozen):
    version: str
    generator: str
    seed: int
    source: dict[str, str]
    scene: SceneGraph
    episodes: tuple[Episode, ...]


@lru_cache(maxsize=4)
def load_dataset(path: str | None = None) -> ChaosDataset:
    """The shipped dataset (or the file at ``path``), parsed once per process."""
    target = Path(path) if path is not None else DATASET_PATH
    try:
        text = target.read_text(encoding="utf-8")
    except OSError as exc:
        raise SimulationError(f"cannot read the VirtualHome-ChaOS dataset {target}: {exc}") from None
    return ChaosDataset.model_validate_json(text)
