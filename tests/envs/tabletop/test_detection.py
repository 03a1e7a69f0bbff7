"""The official detector: what the tabletop reports, whatever really happened."""

from __future__ import annotations

from lera_flow.action_schemas.plan import Action
from lera_flow.envs.tabletop.detection import OfficialDetector


def report(detector: OfficialDetector, action: Action, *, on: set[tuple[str, str]] = frozenset(),
           goals: bool = False) -> bool:
    return detector.report(action, on_top=lambda o, s: (o, s) in on, goals_hold=lambda: goals)


def test_locate_and_pick_are_always_reported_ok() -> None:
    d = OfficialDetector()
    assert report(d, Action.of("locate", "cyan block"))
    assert report(d, Action.of("pick", "cyan block"))  # even if the gripper closed on nothing
    assert d.named_in_gripper == "cyan block"


def test_place_is_judged_by_the_block_the_last_pick_named() -> None:
    d = OfficialDetector()
    assert not report(d, Action.of("place", "red bowl"), on={("cyan block", "red bowl")})  # no pick yet
    report(d, Action.of("pick", "cyan block"))
    assert report(d, Action.of("place", "red bowl"), on={("cyan block", "red bowl")})
    assert d.named_in_gripper is None
    report(d, Action.of("pick", "gray block"))
    assert not report(d, Action.of("place", "red bowl"), on={("cyan block", "red bowl")})


def test_done_is_reported_by_the_goals() -> None:
    d = OfficialDetector()
    assert report(d, Action.of("done"), goals=True)
    assert not report(d, Action.of("done"), goals=False)


def test_reset_forgets_the_named_block() -> None:
    d = OfficialDetector()
    report(d, Action.of("pick", "cyan block"))
    d.reset()
    assert not report(d, Action.of("place", "red bowl"), on={("cyan block", "red bowl")})
