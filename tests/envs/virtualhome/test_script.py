"""Script lines <-> plan actions."""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st

from lera_flow.envs.virtualhome.script import action_from_line, line_from_action, parse_arg, plan_from_lines

_names = st.from_regex(r"[a-z][a-z_]{0,15}", fullmatch=True)
_refs = st.tuples(_names, st.integers(0, 99999))


@given(st.sampled_from(["WALK", "GRAB", "OPEN", "PUTIN", "SWITCHON"]), st.lists(_refs, min_size=1, max_size=2))
def test_lines_round_trip(action, refs) -> None:
    line = f"[{action}] " + " ".join(f"<{n}> ({i})" for n, i in refs)
    parsed = action_from_line(line)
    assert parsed.name == action.lower()
    assert parsed.args == tuple(f"{n} ({i})" for n, i in refs)
    assert line_from_action(parsed) == line


def test_argument_forms() -> None:
    assert parse_arg("<microwave> (297)").canonical() == "microwave (297)"
    assert parse_arg("microwave(297)").canonical() == "microwave (297)"
    assert parse_arg("Kitchen Counter").canonical() == "kitchen_counter"
    assert parse_arg("(297)") is None
    assert len(plan_from_lines(["[WALK] <microwave> (297)", "[OPEN] <microwave> (297)"])) == 2
