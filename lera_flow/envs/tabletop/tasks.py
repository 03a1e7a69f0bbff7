"""The ten tabletop tasks of the LERa PyBullet experiment (DESIGN.md section 7), as data.

Each row names the objects in the scene, the ground-truth pick/place pairs,
the goal pairs (object, support) and two wordings of the goal: the official
task's information in our own words (the default) and lera-flow's clearer text. ``build_task`` turns a row into the shared
``Task`` value with the full ground-truth plan (locate, pick, locate, place per
pair, then ``done()``). Scene building and checking live elsewhere.
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict

from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.envs.base import Task
from lera_flow.envs.tabletop.options import TaskText


class GoalPair(BaseModel):
    """``obj`` must end on top of ``support`` (a block, or inside a bowl)."""

    model_config = ConfigDict(frozen=True)

    obj: str
    support: str

    def __str__(self) -> str:
        return f"{self.obj} on {self.support}"


class TaskSpec(BaseModel):
    """One row of the task table."""

    model_config = ConfigDict(frozen=True)

    task_id: int
    instruction: str
    """The goal as the official task states it (its information, in our words): the default."""
    clear_instruction: str
    """lera-flow's earlier, more explicit wording (``--env-opt task_text=clear``); for tasks
    5, 6 and 10 it spells out the mapping or the order the official text leaves to the reader."""
    blocks: tuple[str, ...]
    """Block colors, e.g. ``("cyan", "gray")`` -> ``cyan block``, ``gray block``."""
    bowls: tuple[str, ...]
    moves: tuple[tuple[str, str], ...]
    """Ground-truth (object, target) pairs, in plan order."""
    goals: tuple[GoalPair, ...]

    @property
    def objects(self) -> tuple[str, ...]:
        return tuple(f"{c} block" for c in self.blocks) + tuple(f"{c} bowl" for c in self.bowls)


def _pairs(*pairs: str) -> tuple[GoalPair, ...]:
    """``"cyan block/red bowl"`` strings -> goal pairs."""
    return tuple(GoalPair(obj=o, support=s) for o, s in (p.split("/") for p in pairs))


def _moves(*moves: str) -> tuple[tuple[str, str], ...]:
    return tuple((o, t) for o, t in (m.split("->") for m in moves))


TASK_TABLE: tuple[TaskSpec, ...] = (
    TaskSpec(
        task_id=1,
        instruction="Put the cyan block in the red bowl.",
        clear_instruction="Put the cyan block in the red bowl.",
        blocks=("cyan", "gray", "pink", "brown"),
        bowls=("red",),
        moves=_moves("cyan block->red bowl"),
        goals=_pairs("cyan block/red bowl"),
    ),
    TaskSpec(
        task_id=2,
        instruction="Put the blocks in the bowls with the same color.",
        clear_instruction="Put the blocks in the bowls with the same color.",
        blocks=("blue", "red"),
        bowls=("blue", "red"),
        moves=_moves("blue block->blue bowl", "red block->red bowl"),
        goals=_pairs("blue block/blue bowl", "red block/red bowl"),
    ),
    TaskSpec(
        task_id=3,
        instruction="Put the cyan block in the red bowl, then put the brown block on the cyan block.",
        clear_instruction="Put the cyan block in the red bowl, then put the brown block on the cyan block.",
        blocks=("cyan", "gray", "pink", "brown"),
        bowls=("red",),
        moves=_moves("cyan block->red bowl", "brown block->cyan block"),
        goals=_pairs("cyan block/red bowl", "brown block/cyan block"),
    ),
    TaskSpec(
        task_id=4,
        instruction="Stack all the blocks on each other in the red bowl.",
        clear_instruction="Stack all the blocks on each other in the red bowl.",
        blocks=("blue", "red", "green"),
        bowls=("red",),
        moves=_moves("blue block->red bowl", "red block->blue block", "green block->red block"),
        goals=_pairs("blue block/red bowl", "red block/red bowl", "green block/red bowl"),
    ),
    TaskSpec(
        task_id=5,
        instruction="Put the blocks in the bowls following one clockwise rotation of the blocks' colors.",
        clear_instruction="Put the blocks in the bowls by rotating their colors one step clockwise "
        "(blue to red, red to green, green to blue).",
        blocks=("blue", "red", "green"),
        bowls=("blue", "red", "green"),
        moves=_moves("blue block->red bowl", "red block->green bowl", "green block->blue bowl"),
        goals=_pairs("blue block/red bowl", "red block/green bowl", "green block/blue bowl"),
    ),
    TaskSpec(
        task_id=6,
        instruction="Put the blocks in the bowls following two clockwise rotations of the blocks' colors.",
        clear_instruction="Put the blocks in the bowls by rotating their colors two steps clockwise "
        "(blue to green, red to blue, green to red).",
        blocks=("blue", "red", "green"),
        bowls=("blue", "red", "green"),
        moves=_moves("blue block->green bowl", "red block->blue bowl", "green block->red bowl"),
        goals=_pairs("blue block/green bowl", "red block/blue bowl", "green block/red bowl"),
    ),
    TaskSpec(
        task_id=7,
        instruction="Build two towers of two blocks each: blue on red and yellow on green.",
        clear_instruction="Build two towers: the blue block on the red block, and the yellow block "
        "on the green block.",
        blocks=("blue", "red", "yellow", "green"),
        bowls=(),
        moves=_moves("blue block->red block", "yellow block->green block"),
        goals=_pairs("blue block/red block", "yellow block/green block"),
    ),
    TaskSpec(
        task_id=8,
        instruction="Build two towers in bowls, blue on red and yellow on green; each tower stands "
        "in the bowl of the same color as the block on its top.",
        clear_instruction="Build two towers in the bowls, each bowl having the color of its tower's top block: "
        "blue on red, and yellow on green.",
        blocks=("blue", "red", "yellow", "green"),
        bowls=("blue", "yellow"),
        moves=_moves(
            "red block->blue bowl",
            "blue block->red block",
            "green block->yellow bowl",
            "yellow block->green block",
        ),
        goals=_pairs(
            "blue block/red block",
            "red block/blue bowl",
            "yellow block/green block",
            "green block/yellow bowl",
        ),
    ),
    TaskSpec(
        task_id=9,
        instruction="Build a pyramid of blocks in which the top contrasts with the block below it. "
        "The blocks are blue, yellow and red; start with the blue one.",
        clear_instruction="Build a pyramid where each top block contrasts with its base, "
        "starting with the blue block.",
        blocks=("blue", "yellow", "red"),
        bowls=(),
        moves=_moves("yellow block->blue block", "red block->yellow block"),
        goals=_pairs("red block/yellow block", "yellow block/blue block"),
    ),
    TaskSpec(
        task_id=10,
        instruction="Build a pyramid of blocks in which the top contrasts with the block below it. "
        "The blocks are blue, yellow and red; start with the blue one. Build it in a bowl whose "
        "color matches none of the blocks.",
        clear_instruction="Build the same pyramid (blue at the base, then yellow, then red) "
        "in the bowl whose color matches no block.",
        blocks=("blue", "yellow", "red"),
        bowls=("blue", "green"),
        moves=_moves("blue block->green bowl", "yellow block->blue block", "red block->yellow block"),
        goals=_pairs("red block/yellow block", "yellow block/blue block", "blue block/green bowl"),
    ),
)

TASK_SPECS: dict[int, TaskSpec] = {spec.task_id: spec for spec in TASK_TABLE}


def ground_truth_plan(moves: tuple[tuple[str, str], ...]) -> Plan:
    """``locate(o), pick(o), locate(t), place(t)`` per move, then ``done()``."""
    actions: list[Action] = []
    for obj, target in moves:
        actions += [Action.of("locate", obj), Action.of("pick", obj)]
        actions += [Action.of("locate", target), Action.of("place", target)]
    actions.append(Action.of("done"))
    return Plan.of(actions)


def build_task(spec: TaskSpec, text: TaskText = "official") -> Task:
    """The task of ``spec`` worded as ``text`` asks: the official goal's information or the clear text."""
    return Task(
        task_id=spec.task_id,
        instruction=spec.instruction if text == "official" else spec.clear_instruction,
        objects=spec.objects,
        plan=ground_truth_plan(spec.moves),
        goals=tuple(str(g) for g in spec.goals),
        family=str(spec.task_id),
    )


TASKS: tuple[Task, ...] = tuple(build_task(spec) for spec in TASK_TABLE)
CLEAR_TASKS: tuple[Task, ...] = tuple(build_task(spec, "clear") for spec in TASK_TABLE)


def tasks_worded(text: TaskText) -> tuple[Task, ...]:
    """The ten tasks with the instruction wording ``text`` (``--env-opt task_text``)."""
    return TASKS if text == "official" else CLEAR_TASKS
