"""``--env-opt`` / ``--agent-opt`` parsing: every bad value is a one-line error naming the option."""

from __future__ import annotations

import pytest

from lera_flow.agent.options import AgentOptions
from lera_flow.envs.tabletop.options import TabletopOptions
from lera_flow.errors import UsageError
from lera_flow.option_assignments import describe_options, parse_assignments


def parse(*pairs: str) -> TabletopOptions:
    return parse_assignments(pairs, TabletopOptions, flag="--env-opt", owner="environment 'tabletop'")


def test_values_are_converted_to_the_field_types() -> None:
    options = parse("drop_probability=1", "drop_places=1", "drops=false")
    assert options.drop_probability == 1.0 and options.drop_places == 1 and options.drops is False
    assert parse() == TabletopOptions()


def test_unknown_key_names_the_known_ones_and_the_closest() -> None:
    with pytest.raises(UsageError) as info:
        parse("drop_probablity=1")
    message = str(info.value)
    assert "'drop_probablity'" in message and "did you mean 'drop_probability'" in message
    assert "drop_places" in message  # the known options are listed


def test_far_off_key_gets_no_suggestion() -> None:
    with pytest.raises(UsageError) as info:
        parse("zzz=1")
    assert "did you mean" not in str(info.value)


def test_an_unknown_field_of_a_mapping_lists_the_options_too() -> None:
    from lera_flow.option_assignments import validate_options

    with pytest.raises(UsageError) as info:
        validate_options({"drop_probablity": 1}, TabletopOptions, flag="--env-opt", owner="environment 'tabletop'")
    message = str(info.value)
    assert "has no option 'drop_probablity' (options: " in message and "drop_places" in message
    assert message.endswith("; did you mean 'drop_probability'?")


@pytest.mark.parametrize("pair", ["drop_probability=2", "drop_places=-1", "drops=maybe", "render_noise=nan"])
def test_out_of_range_or_ill_typed_values_name_the_option(pair: str) -> None:
    with pytest.raises(UsageError, match=f"--env-opt {pair}:"):
        parse(pair)


@pytest.mark.parametrize("pair", ["drop_probability", "=1", ""])
def test_malformed_assignment_is_refused(pair: str) -> None:
    with pytest.raises(UsageError, match="expected KEY=VALUE"):
        parse(pair)


def test_a_key_given_twice_is_refused() -> None:
    with pytest.raises(UsageError, match="given twice"):
        parse("drop_places=1", "drop_places=2")


def test_none_resets_an_optional_option() -> None:
    options = parse_assignments(["oracle_policy=none"], AgentOptions, flag="--agent-opt", owner="the agent")
    assert options.oracle_policy is None
    with pytest.raises(UsageError, match="oracle_policy"):
        parse_assignments(["oracle_policy=halt"], AgentOptions, flag="--agent-opt", owner="the agent")


def test_describe_lists_every_option_with_its_default() -> None:
    rows = {row.name: row for row in describe_options(TabletopOptions)}
    assert set(rows) == set(TabletopOptions.model_fields)
    assert rows["drop_probability"].default == 0.5 and rows["drop_probability"].type == "float"
    assert all(row.description for row in rows.values())
