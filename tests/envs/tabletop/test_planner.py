"""Reference planning in the symbolic blocks world: correct for the states drops produce."""

from __future__ import annotations

from lera_flow.envs.tabletop.planner import TABLE, SymbolicState, holds, plan_moves
from lera_flow.envs.tabletop.tasks import TASK_SPECS, GoalPair


def _simulate(state: SymbolicState, moves, bowls) -> dict[str, str]:
    """Apply moves independently of the planner: a bowl target lands on top of its stack."""
    supports = dict(state.supports)
    for move in moves:
        supports.pop(move.obj, None)
        target = move.target
        if target in bowls:
            stack = [b for b in supports if _under(supports, b, target)]
            tops = [b for b in stack if all(s != b for s in supports.values())]
            target = tops[0] if tops else target
        assert all(s != target for s in supports.values()) or target in bowls, "placing on a covered block"
        supports[move.obj] = target
    return supports


def _under(supports, block, bowl) -> bool:
    cur = supports.get(block)
    while cur is not None and cur != TABLE:
        if cur == bowl:
            return True
        cur = supports.get(cur)
    return False


def _solve(task_id: int, supports: dict[str, str], held: str | None = None):
    spec = TASK_SPECS[task_id]
    blocks = [f"{c} block" for c in spec.blocks]
    bowls = [f"{c} bowl" for c in spec.bowls]
    state = SymbolicState(supports=supports, held=held)
    moves = plan_moves(state, spec.goals, blocks, bowls)
    assert moves is not None
    final = _simulate(state, moves, set(bowls))
    assert all(holds(final, g) for g in spec.goals), (moves, final)
    return moves


def test_solved_state_needs_no_move() -> None:
    assert _solve(1, {"cyan block": "red bowl", "gray block": TABLE, "pink block": TABLE, "brown block": TABLE}) == []


def test_initial_state_plan_is_as_short_as_the_ground_truth() -> None:
    for task_id, spec in TASK_SPECS.items():
        moves = _solve(task_id, {f"{c} block": TABLE for c in spec.blocks})
        assert len(moves) == len(spec.moves)


def test_wrong_block_on_a_needed_support_is_moved_away_first() -> None:
    # task 3 after the cyan block was dropped and the oracle put brown on it on the table
    moves = _solve(3, {"cyan block": TABLE, "brown block": "cyan block", "gray block": TABLE, "pink block": TABLE})
    assert moves[0].obj == "brown block"
    assert len(moves) == 3


def test_held_block_is_placed_first() -> None:
    moves = _solve(2, {"red block": TABLE}, held="blue block")
    assert moves[0].obj == "blue block" and moves[0].already_held


def test_satisfied_pairs_are_kept() -> None:
    # task 8: the left tower is done; only the right one is missing
    supports = {"red block": "blue bowl", "blue block": "red block", "green block": TABLE, "yellow block": TABLE}
    moves = _solve(8, supports)
    assert [m.obj for m in moves] == ["green block", "yellow block"]


def test_holds_counts_stacks_inside_a_bowl() -> None:
    supports = {"blue block": "red bowl", "red block": "blue block", "green block": "red block"}
    for obj in supports:
        assert holds(supports, GoalPair(obj=obj, support="red bowl"))
    assert not holds(supports, GoalPair(obj="blue block", support="red block"))
