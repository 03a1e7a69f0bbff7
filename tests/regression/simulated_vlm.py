"""A simulated vision-language model that answers the fake OpenAI server when cassettes are recorded.

It reads a chat request the way a model reads the prompt (which stage asks,
the instruction, executed actions, old plan, failed action, an Explain output)
and answers Look/Explain with prose and Replan with a plan in varied surface
forms, sometimes with a realistic mistake. Every choice comes from a hash of the
request, so re-recording gives the same replies. Not a model of any real VLM's
accuracy: the rates only make every code path of the replay happen.
"""

from __future__ import annotations

import hashlib
import json
import re
from dataclasses import dataclass
from typing import Any, Literal, Sequence

from tests.fakeserver import FakeReply, ReceivedRequest

Step = tuple[str, "str | None"]
"""An action as (name, argument); ``("done", None)`` for ``done()``."""

StageKind = Literal["look", "explain", "replan", "unknown"]

SURFACE_FORMS: tuple[tuple[str, float], ...] = (
    ("examples", 0.20),  # [locate('cyan block'), ..., done()] exactly like the few-shot lines
    ("prose", 0.15),  # sentences around a "New plan: [...]" line
    ("fence", 0.12),  # ```python block with one call per line
    ("fence_plain", 0.08),  # "Here is the new plan:" + ``` block, no list brackets
    ("numbered", 0.12),  # 1. locate('cyan block') ...
    ("bullets_bare", 0.08),  # - locate(cyan block) (no quotes)
    ("json_strings", 0.08),  # ["locate('cyan block')", ...]
    ("json_objects", 0.05),  # [{"action": "locate", "args": ["cyan block"]}, ...]
    ("one_line", 0.06),  # locate("cyan block"), pick("cyan block"), ...
    ("alias", 0.04),  # place_on_top_of('red bowl') instead of place
    ("prose_mentions_failure", 0.02),  # prose that quotes the failed call before the plan
)
"""How a Replan answer is written, with first-attempt weights."""

MISTAKES = (
    "missing_locate",  # drops the locate before a pick: parses; the pick then grasps nothing at the stale pose
    "no_pick",  # forgets to pick the block up again: parses, the place fails in execution
    "no_done",  # forgets done(): the parser rejects it, a re-ask follows
    "wrong_object",  # "cyan cube" for "cyan block": unknown object, a re-ask follows
    "wrong_target",  # the right kind of object but the wrong one: parses, done() fails later
    "replace_correct",  # moves a block that already sits where it belongs: parses, costs a place
    "refusal",  # prose with no plan at all: a re-ask follows
)

REPLAN_MISTAKES: dict[str, tuple[tuple[str, float], ...]] = {
    # Replan from text only (Ra): the most mistakes.
    "text": (
        ("clean", 0.55), ("missing_locate", 0.10), ("wrong_object", 0.10), ("replace_correct", 0.10),
        ("no_pick", 0.05), ("no_done", 0.05), ("wrong_target", 0.03), ("refusal", 0.02),
    ),
    # Replan that saw the image or a Look description (Baseline, LRa).
    "visual": (
        ("clean", 0.65), ("missing_locate", 0.08), ("wrong_object", 0.08), ("replace_correct", 0.07),
        ("no_pick", 0.04), ("no_done", 0.04), ("wrong_target", 0.02), ("refusal", 0.02),
    ),
    # Replan that follows an Explain output (LERa, ERa): mostly copies its plan.
    "explained": (
        ("clean", 0.80), ("wrong_object", 0.05), ("no_done", 0.05), ("missing_locate", 0.05),
        ("replace_correct", 0.03), ("refusal", 0.02),
    ),
}

EXPLAIN_MISTAKES: tuple[tuple[str, float], ...] = (
    ("clean", 0.75), ("missing_locate", 0.10), ("replace_correct", 0.08), ("wrong_object", 0.04),
    ("no_pick", 0.03),
)

STUBBORN_P = 0.2
"""Chance that a model repeats its mistake after being told the parse error."""

_CALL_RE = re.compile(r"([A-Za-z_]+)\(\s*(?:'([^'\n]*)'|\"([^\"\n]*)\")?\s*\)")
_LISTED_STEP_RE = re.compile(r"^\s*(?:Step\s*)?\d+[.:)]\s*([A-Za-z_]+\([^)\n]*\))", re.MULTILINE)


@dataclass(frozen=True)
class Prompt:
    """What the simulated model reads in a request."""

    stage: StageKind
    digest: str
    """sha256 of the request before any re-ask (text and image hashes)."""
    attempt: int
    """0 for the first ask; k after k re-asks."""
    instruction: str = ""
    executed: tuple[Step, ...] = ()
    old_plan: tuple[Step, ...] = ()
    failed: Step | None = None
    scene: str = ""
    explanation: str = ""
    has_image: bool = False
    previous_answer: str = ""
    error: str = ""

    @property
    def objects(self) -> tuple[str, ...]:
        """Every object name the prompt mentions, in order of first mention."""
        names: dict[str, None] = {}
        for _, arg in (*self.executed, *self.old_plan, *((self.failed,) if self.failed else ())):
            if arg:
                names[arg] = None
        for match in re.finditer(r"\b([a-z]+ (?:block|bowl))\b", self.instruction.lower()):
            names[match.group(1)] = None
        return tuple(names)


# -- reading the request -------------------------------------------------------
def _text_and_images(message: dict[str, Any]) -> tuple[str, list[str]]:
    content = message.get("content")
    if isinstance(content, str):
        return content, []
    texts: list[str] = []
    images: list[str] = []
    for part in content or []:
        if part.get("type") == "text":
            texts.append(str(part.get("text", "")))
        elif part.get("type") == "image_url":
            url = part.get("image_url", {}).get("url", "")
            images.append(hashlib.sha256(url.encode()).hexdigest())
    return "".join(texts), images


def parse_steps(text: str) -> tuple[Step, ...]:
    """Calls such as ``pick('cyan block')`` or ``done()`` in ``text``, in order."""
    return tuple((m.group(1), m.group(2) if m.group(2) is not None else m.group(3)) for m in _CALL_RE.finditer(text))


def _line_value(text: str, label: str) -> str:
    match = re.search(rf"^{re.escape(label)}(.*)$", text, re.MULTILINE)
    return match.group(1).strip() if match else ""


def _between(text: str, start: str, ends: Sequence[str]) -> str:
    at = text.find(start)
    if at < 0:
        return ""
    rest = text[at + len(start):]
    cut = min((i for i in (rest.find(e) for e in ends) if i >= 0), default=len(rest))
    return rest[:cut].strip()


OFFICIAL_EXECUTED = "Actions of the current plan carried out successfully:"
OFFICIAL_PLAN = "Current plan (the first action is the one that did not succeed):"
OFFICIAL_SCENE = "Scene description and thoughts on what went wrong:"
OFFICIAL_IDEAS = "Ideas for solving the problem:"
"""Section headings of the shipped (official-information) templates; the *_plus ones differ."""


def _stage_of(system: str, user: str) -> StageKind:
    if "Answer format:" in user and OFFICIAL_PLAN in user:
        return "replan"
    if "Suggest how the problem can be solved." in user:
        return "explain"
    if "Study the scene and describe" in user:
        return "look"
    if user.rstrip().endswith("New plan:") or "into a new plan" in system:
        return "replan"
    if "Action that failed:" in user or "You are the eyes of a robot" in system:
        return "look"
    if "Current plan (from the failed action on)" in user or "Explain what went wrong" in user:
        return "explain"
    return "unknown"


def _section(text: str, heading: str) -> str:
    """The lines under ``heading`` up to the next blank line ("none" reads as empty)."""
    body = _between(text, heading + "\n", ("\n\n",)) if heading in text else ""
    return "" if body == "none" else body


def _official_prompt(user: str, common: dict[str, Any]) -> Prompt:
    """A request rendered from the shipped templates (one user message, official sections)."""
    plan = parse_steps(_section(user, OFFICIAL_PLAN))
    ends = ("\n" + OFFICIAL_IDEAS, "\nAvailable actions:", "\n" + OFFICIAL_EXECUTED)
    return Prompt(
        **common,
        instruction=_between(user, "Goal:\n", ("\n\n",)),
        executed=parse_steps(_section(user, OFFICIAL_EXECUTED)),
        old_plan=plan,
        failed=plan[0] if plan else None,
        scene=_between(user, OFFICIAL_SCENE + "\n", ends) if OFFICIAL_SCENE in user else "",
        explanation=_between(user, OFFICIAL_IDEAS + "\n", ("\nAnswer format:",)) if OFFICIAL_IDEAS in user else "",
    )


def read_prompt(messages: Sequence[dict[str, Any]]) -> Prompt:
    """The ``Prompt`` of an OpenAI-style message list (as the fake server received it)."""
    first_assistant = next((i for i, m in enumerate(messages) if m.get("role") == "assistant"), len(messages))
    base = list(messages[:first_assistant])
    parsed = [(m.get("role", ""), *_text_and_images(m)) for m in base]
    digest = hashlib.sha256(json.dumps(parsed, sort_keys=True).encode()).hexdigest()
    system = "\n".join(text for role, text, _ in parsed if role == "system")
    user_parts = [(text, images) for role, text, images in parsed if role == "user"]
    user = user_parts[-1][0] if user_parts else ""
    has_image = any(images for _, _, images in parsed)
    attempt = sum(1 for m in messages if m.get("role") == "assistant")
    previous = ""
    error = ""
    if attempt:
        previous = _text_and_images(messages[max(i for i, m in enumerate(messages) if m.get("role") == "assistant")])[0]
        error = _text_and_images(messages[-1])[0] if messages[-1].get("role") == "user" else ""
    stage = _stage_of(system, user)
    common = {"stage": stage, "digest": digest, "attempt": attempt, "has_image": has_image,
              "previous_answer": previous, "error": error}
    if stage != "unknown" and OFFICIAL_PLAN in user:
        return _official_prompt(user, common)
    if stage == "replan":
        failed = parse_steps(_line_value(user, "Failure: the action "))
        return Prompt(
            **common,
            instruction=_line_value(user, "Instruction: "),
            executed=parse_steps(_line_value(user, "Executed actions: ")),
            old_plan=parse_steps(_line_value(user, "Old plan: ")),
            failed=failed[0] if failed else None,
            scene=_between(user, "Scene after the failure: ", ("\nExplanation: ", "\nNew plan:")),
            explanation=_between(user, "Explanation: ", ("\nNew plan:",)),
        )
    if stage == "explain":
        failed = parse_steps(_line_value(user, "The checker reported that this action failed: "))
        return Prompt(
            **common,
            instruction=_line_value(user, "Task: "),
            executed=parse_steps(_between(user, "Actions already carried out:", ("The checker reported", "Current plan"))),
            old_plan=parse_steps(_between(user, "Current plan (from the failed action on):", ("What the camera shows", "Explain what went wrong"))),
            failed=failed[0] if failed else None,
            scene=_between(user, "What the camera shows after the failure:", ("\nExplain what went wrong",)),
        )
    if stage == "look":
        failed = parse_steps(_line_value(user, "Action that failed: "))
        first = parse_steps(_line_value(user, "First action of the current plan: "))
        return Prompt(**common, instruction=_line_value(user, "Goal: "), old_plan=first,
                      failed=failed[0] if failed else None)
    return Prompt(**common)


# -- deterministic choices -----------------------------------------------------
def _unit(digest: str, salt: str) -> float:
    """A number in [0, 1) fixed by (request digest, salt)."""
    return int(hashlib.sha256(f"{digest}:{salt}".encode()).hexdigest()[:13], 16) / 16**13


def choose(digest: str, salt: str, weighted: Sequence[tuple[str, float]]) -> str:
    """One name from ``weighted``, fixed by the request digest and the salt."""
    u = _unit(digest, salt) * sum(w for _, w in weighted)
    for name, weight in weighted:
        if u < weight:
            return name
        u -= weight
    return weighted[-1][0]


# -- what a competent model would plan -----------------------------------------
def _held_before_failure(executed: Sequence[Step], target: str | None) -> str | None:
    """The block that was in the gripper when ``place(target)`` failed."""
    held: str | None = None
    for name, arg in executed:
        if name == "pick":
            held = arg
        elif name == "place":
            held = None
    if held:
        return held
    located = [a for n, a in executed if n == "locate" and a and a.endswith("block") and a != target]
    return located[-1] if located else None


def completed_pairs(executed: Sequence[Step]) -> list[tuple[str, str]]:
    """(block, target) for every pick followed by a successful place, in order."""
    pairs: list[tuple[str, str]] = []
    held: str | None = None
    for name, arg in executed:
        if name == "pick":
            held = arg
        elif name == "place" and held and arg:
            pairs.append((held, arg))
            held = None
    return pairs


def _pair(obj: str, target: str) -> list[Step]:
    return [("locate", obj), ("pick", obj), ("locate", target), ("place", target)]


def recovery_plan(prompt: Prompt) -> list[Step]:
    """The plan a careful model writes: redo the failed pick/place, then the rest of the old plan."""
    old = list(prompt.old_plan)
    failed = prompt.failed or (old[0] if old else None)
    rest = old[1:] if old and old[0] == failed else old
    plan: list[Step]
    if failed is None:
        plan = rest
    elif failed[0] == "place" and failed[1]:
        obj = _held_before_failure(prompt.executed, failed[1])
        fallback = [o for o in prompt.objects if o.endswith("block") and o != failed[1]]
        obj = obj or (fallback[0] if fallback else None)
        plan = (_pair(obj, failed[1]) if obj else [("locate", failed[1]), failed]) + rest
    elif failed[0] == "pick" and failed[1]:
        plan = [("locate", failed[1]), failed] + rest
    elif failed[0] == "done":
        pairs = completed_pairs(prompt.executed)
        plan = _pair(*pairs[-1]) if pairs else []
    else:
        plan = [failed] + rest
    if not plan or plan[-1] != ("done", None):
        plan = [s for s in plan if s[0] != "done"] + [("done", None)]
    return plan


def _color(name: str) -> str:
    return name.split()[0] if " " in name else name


def apply_mistake(plan: list[Step], mistake: str, prompt: Prompt) -> list[Step] | None:
    """``plan`` with ``mistake`` made, or None when that mistake does not fit this plan."""
    if mistake == "missing_locate":
        for i, (name, arg) in enumerate(plan[:-1]):
            if name == "locate" and plan[i + 1] == ("pick", arg):
                return plan[:i] + plan[i + 1:]
        return None
    if mistake == "no_pick":
        index = next((i for i, s in enumerate(plan) if s[0] == "pick"), None)
        return None if index is None else plan[:index] + plan[index + 1:]
    if mistake == "no_done":
        return plan[:-1] if len(plan) > 1 and plan[-1][0] == "done" else None
    if mistake == "wrong_object":
        block = next((a for n, a in plan if n == "pick" and a and a.endswith(" block")), None)
        if block is None:
            return None
        wrong = f"{_color(block)} cube"
        return [(n, wrong if a == block else a) for n, a in plan]
    if mistake == "wrong_target":
        index = next((i for i, s in enumerate(plan) if s[0] == "place"), None)
        if index is None or not plan[index][1]:
            return None
        target = plan[index][1]
        kind = target.split()[-1]
        held = next((a for n, a in plan[:index] if n == "pick"), None)
        others = [o for o in prompt.objects if o.endswith(kind) and o not in (target, held)]
        if not others:
            return None
        other = others[int(_unit(prompt.digest, "wrong_target") * len(others))]
        out = list(plan)
        out[index] = ("place", other)
        if index > 0 and out[index - 1] == ("locate", target):
            out[index - 1] = ("locate", other)
        return out
    if mistake == "replace_correct":
        held = next((a for n, a in plan if n == "pick"), None)
        pairs = [p for p in completed_pairs(prompt.executed) if p[0] != held]
        if not pairs:
            return None
        return _pair(*pairs[0]) + plan
    raise ValueError(f"unknown mistake {mistake!r}")


# -- writing answers -------------------------------------------------------------
def _call(step: Step, quote: str = "'", alias: bool = False) -> str:
    name, arg = step
    if alias and name == "place":
        name = "place_on_top_of"
    if arg is None:
        return f"{name}()"
    return f"{name}({quote}{arg}{quote})" if quote else f"{name}({arg})"


def _story(plan: Sequence[Step], prompt: Prompt) -> tuple[str, str]:
    """A lead sentence and a closing sentence for prose answers."""
    block = next((a for n, a in plan if n == "pick" and a), "block")
    target = next((a for n, a in plan if n == "place" and a), "target")
    leads = (
        f"The {block} is no longer in the gripper, so it has to be found and grasped again before it can go on the {target}.",
        f"It looks like the {block} slipped during transport. The robot should locate it again and retry.",
        f"Sure. Since the last action did not succeed, I re-planned from the current state of the table.",
    )
    tails = (
        "The remaining steps of the original plan stay as they were.",
        "This finishes the task without touching blocks that are already in place.",
        "Let me know if the robot reports another failure.",
    )
    i = int(_unit(prompt.digest, "lead") * len(leads))
    j = int(_unit(prompt.digest, "tail") * len(tails))
    return leads[i], tails[j]


def render_answer(plan: Sequence[Step], form: str, prompt: Prompt) -> str:
    """``plan`` written in the surface form ``form``."""
    calls = [_call(s) for s in plan]
    listing = "[" + ", ".join(calls) + "]"
    if form == "examples":
        return listing
    if form == "prose":
        lead, tail = _story(plan, prompt)
        return f"{lead}\n\nNew plan: {listing}\n\n{tail}"
    if form == "fence":
        body = ",\n".join(f"    {c}" for c in calls)
        return f"```python\n[\n{body}\n]\n```"
    if form == "fence_plain":
        return "Here is the new plan:\n```\n" + "\n".join(calls) + "\n```"
    if form == "numbered":
        return "New plan:\n" + "\n".join(f"{i}. {c}" for i, c in enumerate(calls, start=1))
    if form == "bullets_bare":
        return "\n".join(f"- {_call(s, quote='')}" for s in plan)
    if form == "json_strings":
        return json.dumps(calls)
    if form == "json_objects":
        return json.dumps([{"action": n, "args": [a] if a is not None else []} for n, a in plan], indent=1)
    if form == "one_line":
        return ", ".join(_call(s, quote='"') for s in plan)
    if form == "alias":
        return "[" + ", ".join(_call(s, alias=True) for s in plan) + "]"
    if form == "prose_mentions_failure":
        failed = _call(prompt.failed) if prompt.failed else "the last action"
        return f"Because {failed} failed, the robot has to start over with the block:\n{listing}"
    raise ValueError(f"unknown surface form {form!r}")


def refusal_text(prompt: Prompt) -> str:
    target = prompt.failed[1] if prompt.failed and prompt.failed[1] else "the target"
    return (
        "I cannot be certain from the information given. The robot should look for the block it was "
        f"carrying, pick it up again and bring it to the {target}, then finish the task."
    )


def _replan_context(prompt: Prompt) -> str:
    if prompt.explanation:
        return "explained"
    return "visual" if (prompt.has_image or prompt.scene) else "text"


def explained_plan(prompt: Prompt) -> list[Step] | None:
    """The numbered plan inside an Explain output, if it is a whole plan."""
    steps = [parse_steps(m.group(1)) for m in _LISTED_STEP_RE.finditer(prompt.explanation)]
    plan = [s[0] for s in steps if s]
    return plan if plan and plan[-1][0] == "done" else None


def replan_answer(prompt: Prompt) -> str:
    if prompt.attempt and _unit(prompt.digest, "stubborn") >= STUBBORN_P:
        # Told the parse error, the model corrects itself and copies the examples' format.
        return render_answer(recovery_plan(prompt), "examples", prompt)
    context = _replan_context(prompt)
    base = explained_plan(prompt) if context == "explained" else None
    plan = base or recovery_plan(prompt)
    mistake = choose(prompt.digest, "replan-mistake", REPLAN_MISTAKES[context])
    form = choose(prompt.digest, f"form-{prompt.attempt}", SURFACE_FORMS)
    if mistake == "refusal":
        return refusal_text(prompt)
    if mistake != "clean":
        plan = apply_mistake(plan, mistake, prompt) or plan
    return render_answer(plan, form, prompt)


def _reason(step: Step, plan: Sequence[Step], index: int) -> str:
    name, arg = step
    if name == "locate":
        picked = index + 1 < len(plan) and plan[index + 1] == ("pick", arg)
        return (f"the {arg} may have moved, so its current position is needed before it is picked up"
                if picked else f"find the {arg} so the arm knows where to put the block")
    if name == "pick":
        return f"grasp the {arg} with the empty gripper"
    if name == "place":
        return f"put the block on the {arg}, as the instruction asks"
    if name == "done":
        return "report that the task is complete"
    return "continue with the original plan"


def explain_answer(prompt: Prompt) -> str:
    plan = recovery_plan(prompt)
    mistake = choose(prompt.digest, "explain-mistake", EXPLAIN_MISTAKES)
    if mistake != "clean":
        plan = apply_mistake(plan, mistake, prompt) or plan
    failed = _call(prompt.failed) if prompt.failed else "the last action"
    done = completed_pairs(prompt.executed)
    kept = "; ".join(f"the {b} is already on the {t}" for b, t in done) or "nothing has been achieved yet"
    if prompt.failed and prompt.failed[0] == "place":
        why = ("The block was most likely dropped while the arm carried it, so the gripper is now empty "
               "and the block lies somewhere on the table.")
    elif prompt.failed and prompt.failed[0] == "done":
        why = "At least one goal does not hold yet, so one of the earlier placements did not stay in place."
    else:
        why = "The action could not be completed in the current state of the table."
    style = choose(prompt.digest, "explain-style", (("numbered", 0.6), ("steps", 0.4)))
    if style == "numbered":
        lines = [f"{i}. {_call(s)} - {_reason(s, plan, i - 1)}." for i, s in enumerate(plan, start=1)]
        return (f"What went wrong: {failed} failed. {why}\n\nWhat still holds: {kept}.\n\n"
                "Corrected plan:\n" + "\n".join(lines))
    lines = [f"Step {i}: {_call(s)}: {_reason(s, plan, i - 1)}." for i, s in enumerate(plan, start=1)]
    return (f"The checker says {failed} failed. {why} Keeping what already worked ({kept}), "
            "the rest of the task becomes:\n" + "\n".join(lines))


def look_answer(prompt: Prompt) -> str:
    failed = prompt.failed
    target = failed[1] if failed and failed[1] else "target"
    variant = int(_unit(prompt.digest, "look") * 3)
    if failed and failed[0] == "place":
        scenes = (
            f"The robot arm has stopped above the table, part-way toward the {target}. The gripper is open "
            f"and holds nothing. A block lies on the table between the start area and the {target}; the "
            f"{target} itself looks unchanged.",
            f"The gripper is open and empty, a little in front of the {target}. One block rests on the "
            "table, slightly rotated, away from where it started.",
            f"I can see the {target} and several blocks on the table. The gripper appears to still be closed, "
            "but no block is visible between its fingers.",
        )
        reasons = (
            "1. The block slipped out of the gripper during transport and fell on the table. Recovery: "
            "locate the block again, pick it up and retry the placement.\n"
            "2. The block was released before the arm reached the target. Recovery: locate both objects "
            "again before placing.\n"
            "3. The grasp was weak from the start. Recovery: grasp the block again, closer to its centre."
        )
    elif failed and failed[0] == "pick":
        scenes = (
            f"The gripper is above the {target} but does not hold it.",
            f"The {target} is on the table; the gripper is next to it and looks open.",
            f"The arm is near the {target}. Something may be on top of it or already in the gripper.",
        )
        reasons = (
            "1. The gripper already holds another block. Recovery: put that block down first.\n"
            f"2. Another block rests on the {target}. Recovery: move the top block away first.\n"
            f"3. The {target} moved after it was located. Recovery: locate it again before picking."
        )
    else:
        scenes = (
            "The arm is back near its home pose with an empty gripper. The blocks are on the table and in the bowls.",
            "Most blocks seem to be where the task wants them, but one stack looks disturbed.",
            "The scene is tidy; the gripper is empty and open.",
        )
        reasons = (
            "1. One of the earlier placements did not stay in place. Recovery: check each goal and redo the "
            "one that does not hold.\n2. A block was put on the wrong object. Recovery: move it to the right one."
        )
    return f"Scene: {scenes[variant]}\n\nPossible reasons for the failure:\n{reasons}"


def reply_text(messages: Sequence[dict[str, Any]]) -> str:
    """The simulated model's answer to an OpenAI-style message list."""
    prompt = read_prompt(messages)
    if prompt.stage == "replan":
        return replan_answer(prompt)
    if prompt.stage == "explain":
        return explain_answer(prompt)
    if prompt.stage == "look":
        return look_answer(prompt)
    return "I am not sure what is being asked."


def estimate_tokens(text: str) -> int:
    """About four characters a token, as for English prose."""
    return max(1, (len(text) + 3) // 4)


def responder(request: ReceivedRequest) -> FakeReply:
    """A ``FakeOpenAIServer`` responder: answers every chat request as the simulated model."""
    text = reply_text(request.messages)
    prompt_tokens = estimate_tokens(request.all_text()) + 255 * len(request.image_urls())
    return FakeReply(text=text, prompt_tokens=prompt_tokens, completion_tokens=estimate_tokens(text))
