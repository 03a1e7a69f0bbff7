"""The official LERa failure detector: what the tabletop reports after each action.

The rules of ``PyBulletExps/utils.py`` (see ``OfficialDetector.report``) and the one
piece of state they need; the true outcome of an action is the environment's business.
"""

from __future__ import annotations

from typing import Callable

from lera_flow.action_schemas.plan import Action


class OfficialDetector:
    """The reported verdicts of the official runner, one action at a time.

    ``locate`` fails only for an unknown object (the environment reports that
    itself), ``pick`` never fails, ``place`` fails unless the block the last
    ``pick`` named ends on top of the target, ``done`` unless every goal holds.
    """

    def __init__(self) -> None:
        self.named_in_gripper: str | None = None
        """The block the last ``pick`` named (the official ``gripper_object``), whatever it grasped."""

    def reset(self) -> None:
        self.named_in_gripper = None

    def report(self, action: Action, *, on_top: Callable[[str, str], bool], goals_hold: Callable[[], bool]) -> bool:
        """The reported verdict of ``action`` (already executed on a known object).

        ``on_top(obj, support)`` and ``goals_hold()`` read the scene after the action.
        """
        if action.name == "pick":
            self.named_in_gripper = action.args[0]
            return True
        if action.name == "place":
            named, self.named_in_gripper = self.named_in_gripper, None
            return named is not None and named != action.args[0] and on_top(named, action.args[0])
        if action.name == "done":
            return goals_hold()
        return True  # locate of a known object
