"""The simulated VLM reads the shipped prompts correctly and answers deterministically and parseably."""

from __future__ import annotations

import pytest

from lera_flow.action_schemas.calls import render_calls
from lera_flow.action_schemas.parser import parse_plan
from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.action_schemas.prompting import prompt_texts
from lera_flow.action_schemas.schema_file import load_action_schema
from lera_flow.errors import PlanError
from lera_flow.messages import Image
from lera_flow.router.litellm_provider import to_openai_messages
from lera_flow.stages.loader import load_stage_spec
from lera_flow.stages.render import render_reask, render_stage
from tests.fakeserver import FakeOpenAIServer, ReceivedRequest
from tests.regression import simulated_vlm as vlm

SCHEMA = load_action_schema("tabletop")
OBJECTS = ("cyan block", "gray block", "pink block", "brown block", "red bowl")
INSTRUCTION = "Put the cyan block in the red bowl, then put the brown block on the cyan block."


def A(name: str, *args: str) -> Action:
    return Action.of(name, *args)


EXECUTED = Plan.of([A("locate", "cyan block"), A("pick", "cyan block"), A("locate", "red bowl")])
REMAINING = Plan.of([
    A("place", "red bowl"), A("locate", "brown block"), A("pick", "brown block"),
    A("locate", "cyan block"), A("place", "cyan block"), A("done"),
])
RECOVERY = [
    ("locate", "cyan block"), ("pick", "cyan block"), ("locate", "red bowl"), ("place", "red bowl"),
    ("locate", "brown block"), ("pick", "brown block"), ("locate", "cyan block"), ("place", "cyan block"),
    ("done", None),
]


TEXTS = prompt_texts(SCHEMA)
SCHEMA_INPUTS = {
    "available_actions": TEXTS["available_actions"], "rules": TEXTS["rules"],
    "failure_hints": TEXTS["failure_hints"], "action_calls": render_calls(SCHEMA, OBJECTS),
}


def replan_messages(*, explanation: str | None = None, executed: Plan = EXECUTED,
                    remaining: Plan = REMAINING, instruction: str = INSTRUCTION) -> list[dict]:
    spec = load_stage_spec("replan")
    variables = {"instruction": instruction, "plan": remaining, "executed": executed,
                 "format_examples": TEXTS["format_examples"], **SCHEMA_INPUTS}
    if explanation is not None:
        variables["explanation"] = explanation
    return to_openai_messages(render_stage(spec, variables))


def explain_messages() -> list[dict]:
    spec = load_stage_spec("explain")
    variables = {"instruction": INSTRUCTION, "plan": REMAINING, "executed": EXECUTED,
                 "scene": "A block lies on the table.", **SCHEMA_INPUTS}
    return to_openai_messages(render_stage(spec, variables))


def look_messages(png: bytes = b"\x89PNG fake frame") -> list[dict]:
    spec = load_stage_spec("look")
    variables = {"instruction": INSTRUCTION, "plan": REMAINING, "executed": EXECUTED,
                 "image": Image(png=png, label="frame"), "failure_hints": TEXTS["failure_hints"]}
    return to_openai_messages(render_stage(spec, variables))


def as_plan(steps: list[vlm.Step]) -> Plan:
    return Plan.of([A(n, *([a] if a is not None else [])) for n, a in steps])


def test_reads_the_replan_prompt_fields() -> None:
    prompt = vlm.read_prompt(replan_messages())
    assert prompt.stage == "replan"
    assert prompt.instruction == INSTRUCTION
    assert prompt.executed == (("locate", "cyan block"), ("pick", "cyan block"), ("locate", "red bowl"))
    assert prompt.old_plan[0] == ("place", "red bowl") and prompt.old_plan[-1] == ("done", None)
    assert prompt.failed == ("place", "red bowl")
    assert prompt.attempt == 0 and not prompt.has_image and prompt.explanation == ""


def test_reads_look_and_explain_prompts() -> None:
    look = vlm.read_prompt(look_messages())
    assert look.stage == "look" and look.has_image and look.failed == ("place", "red bowl")
    explain = vlm.read_prompt(explain_messages())
    assert explain.stage == "explain"
    assert explain.executed == (("locate", "cyan block"), ("pick", "cyan block"), ("locate", "red bowl"))
    assert explain.old_plan == tuple(RECOVERY[3:])
    assert explain.scene == "A block lies on the table."


def test_recovery_plan_regrasps_the_dropped_block_and_keeps_the_rest() -> None:
    assert vlm.recovery_plan(vlm.read_prompt(replan_messages())) == RECOVERY


def test_replies_are_deterministic_and_depend_on_the_request() -> None:
    messages = replan_messages()
    assert vlm.reply_text(messages) == vlm.reply_text([dict(m) for m in messages])
    looks = {vlm.reply_text(look_messages(bytes([i]) * 20)) for i in range(12)}
    assert len(looks) > 1, "the Look answer should depend on the image"


@pytest.mark.parametrize("form", [name for name, _ in vlm.SURFACE_FORMS if name != "prose_mentions_failure"])
def test_every_surface_form_parses_to_the_plan(form: str) -> None:
    prompt = vlm.read_prompt(replan_messages())
    text = vlm.render_answer(RECOVERY, form, prompt)
    assert parse_plan(text, SCHEMA, OBJECTS) == as_plan(RECOVERY), text


def test_the_wrong_object_and_missing_done_mistakes_are_parse_errors() -> None:
    prompt = vlm.read_prompt(replan_messages())
    wrong = vlm.apply_mistake(RECOVERY, "wrong_object", prompt)
    assert wrong is not None and ("pick", "cyan cube") in wrong
    with pytest.raises(PlanError, match="cyan cube"):
        parse_plan(vlm.render_answer(wrong, "examples", prompt), SCHEMA, OBJECTS)
    no_done = vlm.apply_mistake(RECOVERY, "no_done", prompt)
    assert no_done == RECOVERY[:-1]
    with pytest.raises(PlanError):
        parse_plan(vlm.render_answer(no_done, "examples", prompt), SCHEMA, OBJECTS)
    with pytest.raises(PlanError):
        parse_plan(vlm.refusal_text(prompt), SCHEMA, OBJECTS)


def test_executable_mistakes_parse_but_change_the_plan() -> None:
    later = Plan.of([*EXECUTED, A("place", "red bowl"), A("locate", "brown block"), A("pick", "brown block"),
                     A("locate", "cyan block")])
    remaining = Plan.of([A("place", "cyan block"), A("done")])
    instruction = f"{INSTRUCTION} Leave the gray block alone."
    prompt = vlm.read_prompt(replan_messages(executed=later, remaining=remaining, instruction=instruction))
    plan = vlm.recovery_plan(prompt)
    assert plan == [("locate", "brown block"), ("pick", "brown block"), ("locate", "cyan block"),
                    ("place", "cyan block"), ("done", None)]
    missing = vlm.apply_mistake(plan, "missing_locate", prompt)
    assert missing == plan[1:]
    assert vlm.apply_mistake(plan, "no_pick", prompt) == [plan[0], *plan[2:]]
    again = vlm.apply_mistake(plan, "replace_correct", prompt)
    assert again is not None and again[:4] == [("locate", "cyan block"), ("pick", "cyan block"),
                                               ("locate", "red bowl"), ("place", "red bowl")]
    wrong_target = vlm.apply_mistake(plan, "wrong_target", prompt)
    assert wrong_target is not None and ("place", "gray block") in wrong_target
    for steps in (missing, again, wrong_target):
        assert parse_plan(vlm.render_answer(steps, "examples", prompt), SCHEMA, OBJECTS) == as_plan(steps)


def test_a_reask_usually_gets_a_clean_plan() -> None:
    spec = load_stage_spec("replan")
    fixed = 0
    for i in range(40):
        instruction = f"{INSTRUCTION} (variant {i})"
        first = replan_messages(instruction=instruction)
        follow_up = render_reask(spec, "step 1: unknown object 'cyan cube'", "[pick('cyan cube')]")
        messages = first + [{"role": "assistant", "content": "[pick('cyan cube')]"},
                            {"role": "user", "content": follow_up.text}]
        prompt = vlm.read_prompt(messages)
        assert prompt.attempt == 1 and prompt.digest == vlm.read_prompt(first).digest
        try:
            fixed += parse_plan(vlm.reply_text(messages), SCHEMA, OBJECTS) == as_plan(RECOVERY)
        except PlanError:
            pass
    assert 20 <= fixed < 40, "most re-asks are fixed, a stubborn few are not"


def test_the_replan_follows_the_explain_plan() -> None:
    explanation = vlm.explain_answer(vlm.read_prompt(explain_messages()))
    prompt = vlm.read_prompt(replan_messages(explanation=explanation))
    assert prompt.explanation.startswith(explanation.splitlines()[0])
    assert vlm.explained_plan(prompt) is not None


def test_every_form_and_mistake_occurs_over_many_requests() -> None:
    forms: set[str] = set()
    mistakes: set[str] = set()
    for i in range(400):
        digest = f"{i:064x}"
        forms.add(vlm.choose(digest, "form-0", vlm.SURFACE_FORMS))
        mistakes.add(vlm.choose(digest, "replan-mistake", vlm.REPLAN_MISTAKES["text"]))
    assert forms == {name for name, _ in vlm.SURFACE_FORMS}
    assert mistakes == {"clean", *vlm.MISTAKES}


def test_the_fake_server_answers_as_the_simulated_vlm() -> None:
    messages = replan_messages()
    request = ReceivedRequest(method="POST", path="/v1/chat/completions", headers={},
                              body={"model": "sim-vlm", "messages": messages}, raw=b"")
    reply = vlm.responder(request)
    assert reply.text == vlm.reply_text(messages)
    assert reply.prompt_tokens > 100 and reply.completion_tokens >= 1
    with FakeOpenAIServer(vlm.responder) as server:  # the responder plugs into the real server
        assert server.url.startswith("http://127.0.0.1:")
