"""The injected failure of the LERa protocol: a held block let go half-way to its target.

``Drops`` decides which place calls drop (the first ``drop_places`` calls, each
with ``drop_probability``, drawn from the scenario's "drops" stream), carries a
dropping place out and logs where each block landed. Ordinary motions are
``motions``; where a block lands is left to physics.
"""

from __future__ import annotations

import numpy as np
from pydantic import BaseModel, ConfigDict

from lera_flow.envs.base import StepOutcome
from lera_flow.envs.tabletop import friction, motions
from lera_flow.envs.tabletop.layout import drop_point
from lera_flow.envs.tabletop.options import TabletopOptions
from lera_flow.envs.tabletop.planner import TABLE
from lera_flow.envs.tabletop.robot import GRIPPER_OPEN
from lera_flow.envs.tabletop.scene import TABLE_TOP, kind_of
from lera_flow.envs.tabletop.world import Position, World

DROP_PAUSE_STEPS = 240
"""After letting a block go mid-carry the arm waits this long, slowing to a stop (1 s at 1/240 s;
the official code pauses 240 steps of 1/480 s), then carries on to the target."""


class DropRecord(BaseModel):
    """One injected drop: where the gripper let the block go and where physics put it."""

    model_config = ConfigDict(frozen=True)

    block: str
    target: str
    believed: Position
    """Where the robot believes the block is (its pose when last located): a pick goes there."""
    gripper: Position
    """The grasp point when the block was let go."""
    released: Position
    """The block's centre when it was let go."""
    landed: Position
    """The block's centre after the scene came to rest."""
    pick_problem: str = ""
    """Why a located pick could not grasp it where it landed (empty: it can be picked)."""


class Drops:
    """The drops of the current scenario: place calls counted, drops made, in order."""

    def __init__(self, options: TabletopOptions, probe: motions.PickProbe) -> None:
        self.options = options
        self.probe = probe
        """Where a friction pick of a dropped block is tried (``DropRecord.pick_problem``)."""
        self.place_calls = 0
        self.count = 0
        self.log: list[DropRecord] = []
        self._rng: np.random.Generator | None = None

    def reset(self, rng: np.random.Generator) -> None:
        """A new scenario, whose drops are drawn from ``rng``."""
        self.place_calls = 0
        self.count = 0
        self.log = []
        self._rng = rng

    def count_place(self, *, drops: bool, places: int, probability: float) -> bool:
        """Count a place call; True when this call drops the held object (with ``drops`` on, each
        of the first ``places`` calls with ``probability``)."""
        self.place_calls += 1
        if not drops or self.place_calls > places:
            return False
        assert self._rng is not None
        return bool(self._rng.random() < probability)

    def drop(self, world: World, carry: motions.Carry) -> StepOutcome:
        """Let the held block go half-way to ``carry.over``, then carry on (friction grasp: with the
        arm moving, down to ``carry.release`` over the target and up again, as the official arm;
        assisted: with the arm stopped)."""
        arm = world.arm
        held, target, over = carry.held, carry.target, carry.over
        start = arm.grasp_point()
        if self.options.grasp == "friction" and self.options.drop_landing == "physical":
            arm.move_to(over, friction.FIXED_YAW, cartesian_speed=friction.DROP_CARRY_SPEED, until=0.5)
            gripper, released = arm.grasp_point(), world.position(held)
            friction.let_go(arm, steps=0)
            arm.coast(DROP_PAUSE_STEPS)  # the official arm slows down while the block falls
            arm.move_to(over)
            arm.move_to((over[0], over[1], carry.release), stop=True)
            arm.move_to((over[0], over[1], friction.HOVER_HEIGHT))
            arm.move_to(world.home_point)
            return self._dropped(world, held, target, gripper, released)
        if self.options.drop_landing == "free_spot":
            hx, hy, _ = world.position(held)
            others = {n: p[:2] for n, p in world.positions().items() if n != held}
            px, py = drop_point((hx, hy), (over[0] - start[0] + hx, over[1] - start[1] + hy), others)
            release_at = (px + start[0] - hx, py + start[1] - hy, over[2])
        else:
            release_at = tuple((a + b) / 2 for a, b in zip(start, over))
        arm.move_to(release_at, stop=True)  # stop before letting go
        gripper, released = arm.grasp_point(), world.position(held)
        arm.release()
        arm.set_gripper(GRIPPER_OPEN, steps=0)  # the fingers open on the way
        if self.options.drop_landing == "physical":
            arm.step(DROP_PAUSE_STEPS)  # the arm holds still while the block falls
            arm.move_to(over)  # ... and then carries on to the target with an empty gripper
        elif self.options.grasp == "friction":
            arm.move_to((release_at[0], release_at[1], friction.HOVER_HEIGHT))  # rise clear of the blocks
        arm.move_to(world.home_point)  # back to rest: the camera sees the scene and the empty gripper
        return self._dropped(world, held, target, gripper, released)

    def _dropped(self, world: World, held: str, target: str, gripper: Position, released: Position) -> StepOutcome:
        """Let the scene come to rest after a drop, log it and report it."""
        world.settle()
        self.count += 1
        landed = world.position(held)
        self.log.append(DropRecord(
            block=held, target=target, believed=world.believed[held].position,
            gripper=gripper, released=released, landed=landed,
            pick_problem=motions.pick_problem(world, held, self.probe),
        ))
        message = f"the {held} was dropped during transport to the {target} and {lies(world, held)}"
        return StepOutcome(success=world.holds(held, target), message=message, fault="drop")


def lies(world: World, block: str) -> str:
    """Where a dropped block ended up, in words."""
    if world.position(block)[2] < TABLE_TOP - 0.01:
        return "fell off the table"
    where = world.symbolic_state().supports.get(block, TABLE)
    if where == TABLE:
        return "lies on the table"
    return f"landed {'in' if kind_of(where) == 'bowl' else 'on'} the {where}"
