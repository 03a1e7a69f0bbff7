"""The shipped pipelines carry, stage by stage, the information items of the official LERa prompts.

Each official prompt (AmpiroMax/LERa, ``llserver/llserver/prompts/prompts_openai.py``
and ``prompts_baseline.py``) is a list of information items; ``ITEMS`` names
them per stage and says how to find each one in what our template renders.
Every variant runs through the real runner (a scripted model answers), and
each request it sends is checked item by item: dropping an item from a
template, or a wire from a pipeline, fails the test that names it.
Sections a variant lacks stay in its Replan prompt, empty, as the official
LRa and Ra leave them.
"""

from __future__ import annotations

from typing import Callable

import pytest

from lera_flow.action_schemas.calls import render_calls
from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.action_schemas.prompting import prompt_texts
from lera_flow.action_schemas.schema_file import load_action_schema
from lera_flow.pipeline.examples import example_image
from lera_flow.pipeline.loader import load_pipeline
from lera_flow.pipeline.result import ReplanInputs
from lera_flow.pipeline.runner import run_pipeline
from lera_flow.router import Router, ScriptedProvider
from lera_flow.router.request import CompletionRequest

SCHEMA = load_action_schema("tabletop")
TEXTS = prompt_texts(SCHEMA)
OBJECTS = ("cyan block", "gray block", "red bowl")
INSTRUCTION = "Put the cyan block in the red bowl."
EARLIER = Plan.of([Action.of("locate", "gray block")])  # executed before the last replan
IN_PLAN = Plan.of([Action.of("locate", "cyan block"), Action.of("pick", "cyan block"),
                   Action.of("locate", "red bowl")])
REMAINING = Plan.of([Action.of("place", "red bowl"), Action.of("done")])
LOOK_OUT = "LOOK-SAYS: the cyan block lies on the table."
EXPLAIN_OUT = "EXPLAIN-SAYS: locate and pick the cyan block again."
PLAN_OUT = "[locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'), done()]"
FRAMES = tuple(example_image().model_copy(update={"label": f"frame {i}"}) for i in range(4))

Check = Callable[[str, CompletionRequest], bool]


def has(text: str) -> Check:
    return lambda prompt, _request: text in prompt


def section(heading: str, body: str) -> Check:
    """``heading`` followed by ``body`` (an empty body: the heading, then a blank line)."""
    return lambda prompt, _request: f"{heading}\n{body}\n" in prompt if body else f"{heading}\n\n" in prompt


def images(count: int) -> Check:
    return lambda _prompt, request: sum(len(m.images) for m in request.messages) == count


FAILURE_NOTICE = has("most recent action did not succeed")
GOAL = section("Goal:", INSTRUCTION)
EXECUTED = section("Actions of the current plan carried out successfully:", "[locate('cyan block'), "
                   "pick('cyan block'), locate('red bowl')]")
CURRENT_PLAN = section("Current plan (the first action is the one that did not succeed):",
                       "[place('red bowl'), done()]")
HINT = has(TEXTS["failure_hints"])
DESCRIPTIONS = has(TEXTS["available_actions"])
RULES = has(TEXTS["rules"])
CALLS = has(render_calls(SCHEMA, OBJECTS))
ANSWER_FORMAT = has("Answer with the new plan only")
FORMAT_EXAMPLES = has(TEXTS["format_examples"])
SCENE = "Scene description and thoughts on what went wrong:"
IDEAS = "Ideas for solving the problem:"

ITEMS: dict[str, dict[str, Check]] = {
    "look": {
        "failure notice": FAILURE_NOTICE,
        "describe objects, arm and gripper": has("each object and where it is, the robot's arm (or body) and "
                                                 "where it is, and its gripper (or hands): where it is and what it holds"),
        "drop hint": HINT,
        "actions carried out in the current plan": EXECUTED,
        "the whole current plan": CURRENT_PLAN,
        "goal": GOAL,
    },
    "explain": {
        "failure notice": FAILURE_NOTICE,
        "suggest a fix": has("Suggest how the problem can be solved."),
        "drop hint, with the gripper moving on": has(TEXTS["explain_failure_hints"]),
        "new plan with a reason per action": has("give a short reason for each action you choose"),
        "only available actions, no combinations": has("no actions merged into one"),
        "action descriptions": DESCRIPTIONS,
        "rules of thumb": RULES,
        "Look output": section(SCENE, LOOK_OUT),
        "every action for every object": CALLS,
        "actions carried out in the current plan": EXECUTED,
        "current plan": CURRENT_PLAN,
        "goal": GOAL,
    },
    "replan": {
        "failure notice": FAILURE_NOTICE,
        "write a new plan": has("Write a new plan that reaches the goal."),
        "drop hint": HINT,
        "action descriptions": DESCRIPTIONS,
        "rules of thumb": RULES,
        "answer format": ANSWER_FORMAT,
        "answer examples": FORMAT_EXAMPLES,
        "actions carried out in the current plan": EXECUTED,
        "current plan": CURRENT_PLAN,
        "every action for every object": CALLS,
        "goal": GOAL,
    },
}
ITEMS["baseline"] = {**ITEMS["replan"], "camera frame": images(1)}
SCENE_FILLED = section(SCENE, LOOK_OUT)
IDEAS_FILLED = section(IDEAS, EXPLAIN_OUT)

VARIANTS: dict[str, dict[str, dict[str, Check]]] = {
    "lera": {
        "look": {**ITEMS["look"], "camera frame": images(1)},
        "explain": ITEMS["explain"],
        "replan": {**ITEMS["replan"], "Look output": SCENE_FILLED, "Explain output": IDEAS_FILLED},
    },
    "lera-4frames": {
        "look": {**ITEMS["look"], "the last four frames": images(4)},
        "explain": ITEMS["explain"],
        "replan": {**ITEMS["replan"], "Look output": SCENE_FILLED, "Explain output": IDEAS_FILLED},
    },
    "lra": {
        "look": {**ITEMS["look"], "camera frame": images(1)},
        "replan": {**ITEMS["replan"], "Look output": SCENE_FILLED, "empty Explain section": section(IDEAS, "")},
    },
    "era": {  # the official ERa: Look runs without an image
        "look": {**ITEMS["look"], "no image": images(0)},
        "explain": ITEMS["explain"],
        "replan": {**ITEMS["replan"], "Look output": SCENE_FILLED, "Explain output": IDEAS_FILLED},
    },
    "ra": {
        "replan": {**ITEMS["replan"], "no image": images(0), "empty Look section": section(SCENE, ""),
                   "empty Explain section": section(IDEAS, "")},
    },
    "baseline": {"replan": ITEMS["baseline"]},
}


def sent_requests(pipeline_name: str) -> dict[str, CompletionRequest]:
    """Run the pipeline once through the real runner; the request each stage sent."""
    pipeline = load_pipeline(pipeline_name, default_model="scripted")
    scripted = ScriptedProvider({"look": [LOOK_OUT], "explain": [EXPLAIN_OUT], "replan": [PLAN_OUT]})
    inputs = ReplanInputs(
        instruction=INSTRUCTION, image=FRAMES[-1], images=FRAMES,
        executed_actions=Plan.of(list(EARLIER) + list(IN_PLAN)), executed_in_plan=IN_PLAN,
        failed_action=REMAINING[0], remaining_plan=REMAINING, plan=Plan.of(list(IN_PLAN) + list(REMAINING)),
        objects=OBJECTS,
    )
    result = run_pipeline(pipeline, inputs, Router(providers={"scripted": scripted}))
    assert result.ok, result.failure
    return {request.stage: request for request in scripted.requests}


def prompt_text(request: CompletionRequest) -> str:
    return "\n".join(m.text for m in request.messages) + "\n"


CASES = [(variant, stage, item) for variant, stages in VARIANTS.items()
         for stage, items in stages.items() for item in items]


@pytest.fixture(scope="module")
def requests() -> dict[str, dict[str, CompletionRequest]]:
    return {variant: sent_requests(variant) for variant in VARIANTS}


@pytest.mark.parametrize(("variant", "stage", "item"), CASES, ids=[" / ".join(c) for c in CASES])
def test_the_official_information_item_is_in_the_prompt(requests, variant: str, stage: str, item: str) -> None:  # type: ignore[no-untyped-def]
    request = requests[variant][stage]
    assert VARIANTS[variant][stage][item](prompt_text(request), request), (variant, stage, item)


@pytest.mark.parametrize("variant", sorted(VARIANTS))
def test_each_variant_runs_exactly_its_stages(requests, variant: str) -> None:  # type: ignore[no-untyped-def]
    assert sorted(requests[variant]) == sorted(VARIANTS[variant])


def test_only_the_current_plans_actions_count_as_carried_out(requests) -> None:  # type: ignore[no-untyped-def]
    # the official prompts show what the plan being repaired executed, not the whole episode
    heading = "Actions of the current plan carried out successfully:\n"
    for variant, stages in requests.items():
        for stage, request in stages.items():
            carried_out = prompt_text(request).split(heading, 1)[1].split("\n\n", 1)[0]
            assert "locate('gray block')" not in carried_out, (variant, stage)
            assert "pick('cyan block')" in carried_out, (variant, stage)


def test_decoding_is_the_official_one(requests) -> None:  # type: ignore[no-untyped-def]
    for stages in requests.values():
        for request in stages.values():
            assert request.decoding.max_tokens == 1000 and request.decoding.temperature is None


def test_a_check_fails_when_its_item_is_missing(requests) -> None:  # type: ignore[no-untyped-def]
    # the checks are not vacuous: each fails on a prompt that lacks its item
    request = requests["lera"]["replan"]
    text = prompt_text(request)
    for item, check in VARIANTS["lera"]["replan"].items():
        assert check(text, request)
    assert not RULES(text.replace(TEXTS["rules"], ""), request)
    assert not SCENE_FILLED(text.replace(LOOK_OUT, ""), request)
    assert not images(1)(text, request)


# -- no more than the official items -------------------------------------------------------
COACHING = {
    "the worked recovery examples": TEXTS["examples"],
    "the *-plus action descriptions": TEXTS["plus_actions"],
    "locate again after a move": "again after that object has moved",
    "bowls cannot be picked": "Bowls cannot be picked",
    "every plan ends with done()": "Every plan ends with done()",
    "the key facts": TEXTS["key_facts"],
}


@pytest.mark.parametrize("variant", sorted(VARIANTS))
def test_the_official_content_prompts_carry_no_coaching(requests, variant: str) -> None:  # type: ignore[no-untyped-def]
    for stage, request in requests[variant].items():
        text = prompt_text(request)
        for item, words in COACHING.items():
            assert words not in text, (variant, stage, item)


def test_the_example_answers_show_the_format_not_a_drop_recovery() -> None:
    # the official three example answers are generic plans: none re-picks a dropped block of the
    # scene being repaired; ours use objects of no task, and one of them has no pick
    answers = TEXTS["format_examples"].splitlines()
    assert len(answers) == 3
    assert answers != [line for line in TEXTS["examples"].splitlines() if line.startswith("New plan:")]
    from lera_flow.envs.tabletop.tasks import TASK_TABLE
    task_objects = {obj for spec in TASK_TABLE for obj in spec.objects}
    assert not any(obj in TEXTS["format_examples"] for obj in task_objects)
    assert any("pick(" not in line for line in answers)


def test_only_explain_adds_that_the_gripper_moves_on(requests) -> None:  # type: ignore[no-untyped-def]
    addition = TEXTS["explain_failure_hints"].replace(TEXTS["failure_hints"], "").strip()
    assert addition
    for variant, stages in requests.items():
        for stage, request in stages.items():
            assert (addition in prompt_text(request)) == (stage == "explain"), (variant, stage)


@pytest.mark.parametrize("variant", ["lera-plus", "lra-plus", "era-plus", "ra-plus", "baseline-plus"])
def test_the_plus_pipelines_keep_the_coaching(variant: str) -> None:
    stages = sent_requests(variant)
    replan = prompt_text(stages["replan"])
    assert TEXTS["examples"] in replan and TEXTS["plus_actions"] in replan
    assert TEXTS["available_actions"] not in replan
