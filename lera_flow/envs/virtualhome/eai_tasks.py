"""The EAI suite (``--env-opt suite=eai``): eai-eval's real tasks, unchanged and as ChaOS variants.

Unchanged tasks come straight from the installed eai-eval: instruction = the
program's title and description, plan = its script, start = its initial
graph, goals = its ``vh_goal``. ChaOS variants (``data/eai_chaos_v1.json``,
written by ``lera_flow.envs.virtualhome.datagen.eai_variants``) change one object's or
container's start state so that the script fails; each names its program, its
change and where the script fails. Task ids follow eai-eval's goal file:
each unchanged task, then its variants (so a task and its variants share
the scene graph a worker has just built).
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict

from lera_flow.envs.virtualhome import eai_material
from lera_flow.envs.virtualhome.chaos_dataset import DATA_DIR, GraphChanges
from lera_flow.envs.virtualhome.goals import goals_from_vh_goal
from lera_flow.envs.virtualhome.graph_tasks import GraphTask
from lera_flow.errors import SimulationError

VARIANTS_VERSION = "eai_chaos_v1"
VARIANTS_PATH = DATA_DIR / f"{VARIANTS_VERSION}.json"

UNRUNNABLE: dict[str, str] = {
    "688_1": "its shipped script does not run in the shipped simulator (step 17 grabs a glass the agent "
    "already holds) and its goal, one glass in both hands, cannot be reached",
}
"""Programs whose shipped script fails in the shipped simulator."""
NO_GOAL = "eai-eval defines no goal condition for it (an empty vh_goal), so no episode of it can succeed"


def excluded() -> dict[str, str]:
    """Programs with goal definitions that the suite leaves out, and why."""
    out = dict(UNRUNNABLE)
    for definition in eai_material.goal_definitions().values():
        if not definition.conditions and not definition.actions:
            out.setdefault(definition.program_id, NO_GOAL)
    return out

ChangeKind = Literal["closed", "switched_on", "unplugged", "inside_closed_container", "moved"]
CHANGE_KINDS: tuple[ChangeKind, ...] = ("closed", "switched_on", "unplugged", "inside_closed_container", "moved")


class _Frozen(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class ExpectedFailure(_Frozen):
    step: int
    """0-based index of the first script step that fails."""
    action: str
    message: str


class Variant(_Frozen):
    """One ChaOS variant of a real task."""

    program_id: str
    change_kind: ChangeKind
    subject: int
    """The node whose start differs (the container, appliance or moved object)."""
    description: str
    """What differs, in words: ``computer (417) is unplugged``."""
    changes: GraphChanges
    expected_failure: ExpectedFailure


class VariantFile(_Frozen):
    version: str
    generator: str
    seed: int
    source: dict[str, str]
    variants: tuple[Variant, ...]


@lru_cache(maxsize=2)
def load_variants(path: str | None = None) -> VariantFile:
    target = Path(path) if path is not None else VARIANTS_PATH
    try:
        return VariantFile.model_validate_json(target.read_text(encoding="utf-8"))
    except OSError as exc:
        raise SimulationError(f"cannot read the EAI ChaOS variants {target}: {exc}") from None


def instruction_of(program: eai_material.Program) -> str:
    """``Write an email. Go to the home office and write an email.``: title, then description."""
    title = program.title.rstrip()
    description = program.description.strip()
    if description:
        description = description[:1].upper() + description[1:]
    if title and title[-1] not in ".!?":
        title += "."
    return f"{title} {description}".strip()


def unchanged_tasks() -> tuple[GraphTask, ...]:
    """Every defined task eai-eval ships a program for, minus ``excluded()``, numbered from 1."""
    programs = eai_material.programs()
    skipped = excluded()
    out: list[GraphTask] = []
    for definition in eai_material.goal_definitions().values():
        if definition.program_id in skipped:
            continue
        program = programs[definition.program_id]
        out.append(
            GraphTask(
                task_id=len(out) + 1,
                family=definition.category,
                instruction=instruction_of(program),
                plan="\n".join(program.script),
                goals=goals_from_vh_goal(definition.conditions, definition.actions),
                graph=program.program_id,
                info={"program_id": program.program_id, "category": definition.category,
                      "variant": "original", "change_kind": None, "expected_failure_step": None},
            )
        )
    return tuple(out)


def with_variants(base: tuple[GraphTask, ...], variants: tuple[Variant, ...]) -> tuple[GraphTask, ...]:
    """Each task of ``base`` followed by its variants, renumbered from 1."""
    by_program: dict[str, list[Variant]] = {}
    for variant in variants:
        by_program.setdefault(variant.program_id, []).append(variant)
    unknown = set(by_program) - {t.graph for t in base}
    if unknown:
        raise SimulationError(f"EAI ChaOS variants of unknown programs: {', '.join(sorted(unknown))}")
    out: list[GraphTask] = []
    for original in base:
        original = original.model_copy(update={"task_id": len(out) + 1})
        out.append(original)
        for variant in by_program.get(original.graph, ()):
            info = {**original.info, "variant": "changed", "change_kind": variant.change_kind,
                    "change": variant.description, "base_task": original.task_id,
                    "expected_failure_step": variant.expected_failure.step}
            out.append(original.model_copy(update={"task_id": len(out) + 1, "changes": variant.changes, "info": info}))
    return tuple(out)


class EaiSource:
    """The EAI suite as a ``TaskSource``: graphs are read from the installed eai-eval."""

    label = "VirtualHome EAI"

    def __init__(self, variants_path: str | None = None, *, with_variants: bool = True) -> None:
        self._variants_path = variants_path
        self._with_variants = with_variants

    def tasks(self) -> tuple[GraphTask, ...]:
        base = unchanged_tasks()
        if not self._with_variants:
            return base
        return with_variants(base, load_variants(self._variants_path).variants)

    def graph(self, key: str) -> dict[str, Any]:
        return eai_material.initial_graph(key)

    def nodes(self, key: str) -> list[dict[str, Any]]:
        return eai_material.initial_nodes(key)
