"""Shared hypothesis strategies for plans, scenes and model-output text (import from here).

Stable names (other test packages rely on them):

- ``COLORS``, ``KINDS``: the tabletop palette and object kinds.
- ``colors()``, ``object_names(kinds=KINDS)``: one ``"<color> <kind>"`` name.
- ``vocabularies(min_blocks=1, max_blocks=6, max_bowls=4)``: tuple of distinct
  tabletop names (at least ``min_blocks`` blocks).
- ``tricky_names()`` / ``tricky_vocabularies()``: names with apostrophes,
  quotes, commas, brackets, backslashes and non-ASCII letters that are still
  allowed by ``lera_flow.action_schemas.vocabulary.object_name_problem``.
- ``Scene`` + ``scenes()``: objects, blocks, bowls and acyclic goal pairs
  ``(object, support)``; ``ground_truth_plan(scene)`` is the LERa-style plan
  (``locate, pick, locate, place`` per pair, then ``done()``);
  ``ground_truth_plans()`` draws one.
- ``block_states(blocks, bowls, max_stack=3)``: a reachable "what rests on
  what" state: ``(supports, held)`` with ``supports[block]`` = ``"table"``, a
  bowl or a clear block, and at most one held block (not in ``supports``).
- ``valid_plans(vocabulary=None)``: arbitrary plans that obey the tabletop
  rules (simulated here independently of the validator), ending with done().
- ``parseable_plans(vocabulary=None)``: any known actions with the right arity
  over the vocabulary, ending with done() (may break preconditions).
- ``SURFACE_FORMATS``, ``surface_text(plan, fmt)``, ``surface_forms(plan)``:
  a plan written the ways models write it (list repr, JSON, numbered, fenced,
  prose around ...); every format parses back to ``plan`` for plain names.
- ``script_text(plan)``: VirtualHome script style, ``[PUTIN] <salmon> (311) <microwave> (297)``
  (names must look like ``<class> (<id>)`` or plain ``<class>``).
- ``model_outputs()``: arbitrary text (unicode, brackets, fences, fragments
  of plans), for "Plan or PlanError, nothing else" properties.
- ``LIST_FORMATS``, ``non_action_entries()``, ``plans_with_a_non_action_entry(plan)``:
  a plan as a list (numbered, bulleted, table, plain lines, bracketed) with one
  entry that is not an action inserted, and the entry's index.
- ``answers_with_insertions(plan)``: ``plan`` as a list with prose, headings, conditionals
  and action lines inserted between its lines, and every action the text writes out.
- ``TABLETOP``: the shipped tabletop ``ActionSchema``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

from hypothesis import strategies as st

from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.action_schemas.render import render_action, render_plan
from lera_flow.action_schemas.schema_file import load_action_schema
from lera_flow.action_schemas.vocabulary import object_name_problem

TABLETOP = load_action_schema("tabletop")

COLORS = ("blue", "red", "green", "yellow", "cyan", "gray", "pink", "brown", "orange", "purple")
KINDS = ("block", "bowl")


def colors() -> st.SearchStrategy[str]:
    return st.sampled_from(COLORS)


def object_names(kinds: tuple[str, ...] = KINDS) -> st.SearchStrategy[str]:
    return st.builds(lambda c, k: f"{c} {k}", colors(), st.sampled_from(kinds))


@st.composite
def vocabularies(draw: st.DrawFn, min_blocks: int = 1, max_blocks: int = 6, max_bowls: int = 4) -> tuple[str, ...]:
    blocks = draw(st.lists(colors(), min_size=min_blocks, max_size=max_blocks, unique=True))
    bowls = draw(st.lists(colors(), max_size=max_bowls, unique=True))
    names = [f"{c} block" for c in blocks] + [f"{c} bowl" for c in bowls]
    return tuple(draw(st.permutations(names)))


_TRICKY_ALPHABET = st.sampled_from(list("abcxyz' \",()[]{}\\:;=<>-éüßЖ‘’“”`#*.0123456789"))


def tricky_names(kind: str | None = None) -> st.SearchStrategy[str]:
    """Allowed names with characters that need care when rendering (optionally ``... block``)."""
    core = st.text(_TRICKY_ALPHABET, min_size=1, max_size=20).map(lambda s: " ".join(s.split()))
    kinds = st.sampled_from(KINDS) if kind is None else st.just(kind)
    names = st.builds(lambda c, k: f"{c} {k}" if c else k, core, kinds)
    return names.filter(lambda n: object_name_problem(n) is None)


@st.composite
def tricky_vocabularies(draw: st.DrawFn) -> tuple[str, ...]:
    blocks = draw(st.lists(tricky_names("block"), min_size=1, max_size=4, unique=True))
    bowls = draw(st.lists(tricky_names("bowl"), max_size=3, unique=True))
    return tuple(blocks + bowls)


@dataclass(frozen=True)
class Scene:
    """A tabletop scene: its objects and the goal pairs (object on support)."""

    objects: tuple[str, ...]
    goal_pairs: tuple[tuple[str, str], ...]

    @property
    def blocks(self) -> tuple[str, ...]:
        return tuple(o for o in self.objects if o.endswith(" block"))

    @property
    def bowls(self) -> tuple[str, ...]:
        return tuple(o for o in self.objects if o.endswith(" bowl"))


@st.composite
def scenes(draw: st.DrawFn) -> Scene:
    """A vocabulary plus acyclic goal pairs: each moved block goes onto a bowl or an earlier support."""
    objects = draw(vocabularies(min_blocks=1))
    blocks = [o for o in objects if o.endswith(" block")]
    bowls = [o for o in objects if o.endswith(" bowl")]
    moved = draw(st.lists(st.sampled_from(blocks), min_size=1, max_size=len(blocks), unique=True))
    pairs: list[tuple[str, str]] = []
    for index, block in enumerate(moved):
        supports = bowls + moved[:index] + [b for b in blocks if b not in moved]
        if not supports:
            continue
        pairs.append((block, draw(st.sampled_from(supports))))
    if not pairs:  # one block and no bowl: nothing can move; add a bowl
        bowl = next(f"{c} bowl" for c in COLORS if f"{c} bowl" not in objects)
        objects = objects + (bowl,)
        pairs = [(moved[0], bowl)]
    return Scene(objects=objects, goal_pairs=tuple(pairs))


def ground_truth_plan(scene: Scene) -> Plan:
    actions: list[Action] = []
    for obj, support in scene.goal_pairs:
        actions += [Action.of("locate", obj), Action.of("pick", obj), Action.of("locate", support), Action.of("place", support)]
    actions.append(Action.of("done"))
    return Plan.of(actions)


def ground_truth_plans() -> st.SearchStrategy[tuple[Scene, Plan]]:
    return scenes().map(lambda s: (s, ground_truth_plan(s)))


@st.composite
def block_states(
    draw: st.DrawFn, blocks: tuple[str, ...], bowls: tuple[str, ...], max_stack: int = 3
) -> tuple[dict[str, str], str | None]:
    order = draw(st.permutations(list(blocks)))
    held = draw(st.one_of(st.none(), st.sampled_from(order))) if order else None
    supports: dict[str, str] = {}
    height: dict[str, int] = {}
    for block in order:
        if block == held:
            continue
        clear = [b for b in supports if b not in supports.values() and height[b] < max_stack]
        support = draw(st.sampled_from(["table", *bowls, *clear]))
        supports[block] = support
        height[block] = height.get(support, 0) + 1
    return supports, held


@st.composite
def valid_plans(draw: st.DrawFn, vocabulary: tuple[str, ...] | None = None) -> tuple[tuple[str, ...], Plan]:
    """(vocabulary, plan) where the plan obeys locate-before-use, empty-before-pick, holding-before-place."""
    objects = vocabulary if vocabulary is not None else draw(vocabularies())
    blocks = [o for o in objects if o.endswith(" block")]
    located: set[str] = set()
    held: str | None = None
    actions: list[Action] = []
    for _ in range(draw(st.integers(0, 14))):
        options: list[Action] = [Action.of("locate", o) for o in objects]
        if held is None:
            options += [Action.of("pick", b) for b in blocks if b in located]
        else:
            options += [Action.of("place", t) for t in objects if t in located and t != held]
        action = draw(st.sampled_from(options))
        if action.name == "locate":
            located.add(action.args[0])
        elif action.name == "pick":
            held = action.args[0]
        else:
            located.discard(held or "")
            held = None
        actions.append(action)
    actions.append(Action.of("done"))
    return objects, Plan.of(actions)


@st.composite
def parseable_plans(draw: st.DrawFn, vocabulary: tuple[str, ...] | None = None) -> tuple[tuple[str, ...], Plan]:
    """(vocabulary, plan) of known actions with the right arity, ending with done()."""
    objects = vocabulary if vocabulary is not None else draw(vocabularies())
    one_arg = st.builds(lambda n, o: Action.of(n, o), st.sampled_from(["locate", "pick", "place"]), st.sampled_from(objects))
    actions = draw(st.lists(one_arg, max_size=12))
    return objects, Plan.of([*actions, Action.of("done")])


# -- surface forms -------------------------------------------------------------

SURFACE_FORMATS = (
    "canonical",
    "str",
    "no_brackets",
    "python_strings",
    "json_strings",
    "json_objects",
    "json_wrapped",
    "python_dicts",
    "markdown_table",
    "numbered_dot",
    "numbered_paren",
    "step_colon",
    "bullets",
    "lines",
    "bare_args",
    "double_quotes",
    "smart_quotes",
    "upper_case",
    "alias",
    "bare_done",
    "spaced",
)
"""Formats ``surface_text`` can write; all parse back to the same plan for plain names."""

_ALIASES = {"place": "place_on_top_of", "pick": "pick_up", "locate": "find"}


def _call(action: Action, quote: str = "'", close: str | None = None, name: str | None = None) -> str:
    close = quote if close is None else close
    inner = ", ".join(f"{quote}{a}{close}" for a in action.args)
    return f"{name or action.name}({inner})"


def _bare(action: Action) -> str:
    return f"{action.name}({', '.join(action.args)})"


def surface_text(plan: Plan, fmt: str) -> str:
    """``plan`` written in surface format ``fmt`` (one of ``SURFACE_FORMATS``)."""
    acts = plan.actions
    if fmt == "canonical":
        return render_plan(plan)
    if fmt == "str":
        return str(plan)
    if fmt == "no_brackets":
        return ", ".join(render_action(a) for a in acts)
    if fmt == "python_strings":
        return repr([render_action(a) for a in acts])
    if fmt == "json_strings":
        return json.dumps([render_action(a) for a in acts])
    if fmt == "json_objects":
        return json.dumps([{"action": a.name, "args": list(a.args)} for a in acts], indent=2)
    if fmt == "json_wrapped":
        return json.dumps({"plan": [{"action": a.name, "args": list(a.args)} for a in acts]})
    if fmt == "python_dicts":
        return repr([{"action": a.name, "args": list(a.args)} for a in acts])
    if fmt == "markdown_table":
        rows = "\n".join(f"| {i} | {render_action(a)} |" for i, a in enumerate(acts, 1))
        return "| step | action |\n|---|---|\n" + rows
    if fmt == "numbered_dot":
        return "\n".join(f"{i}. {render_action(a)}" for i, a in enumerate(acts, 1))
    if fmt == "numbered_paren":
        return "\n".join(f"{i}) {render_action(a)}" for i, a in enumerate(acts, 1))
    if fmt == "step_colon":
        return "\n".join(f"Step {i}: {render_action(a)}" for i, a in enumerate(acts, 1))
    if fmt == "bullets":
        return "\n".join(f"- {render_action(a)}" for a in acts)
    if fmt == "lines":
        return "\n".join(render_action(a) for a in acts)
    if fmt == "bare_args":
        return "[" + ", ".join(_bare(a) for a in acts) + "]"
    if fmt == "double_quotes":
        return "[" + ", ".join(_call(a, '"') for a in acts) + "]"
    if fmt == "smart_quotes":
        return "\n".join(_call(a, "\u2018", "\u2019") if i % 2 else _call(a, "\u201c", "\u201d") for i, a in enumerate(acts))
    if fmt == "upper_case":
        return "[" + ", ".join(_call(a, name=a.name.upper()) for a in acts) + "]"
    if fmt == "alias":
        return "[" + ", ".join(_call(a, name=_ALIASES.get(a.name)) for a in acts) + "]"
    if fmt == "bare_done":
        return "\n".join(f"{i}. {'done' if a.name == 'done' else render_action(a)}" for i, a in enumerate(acts, 1))
    if fmt == "spaced":
        return "[ " + " ,  ".join(_call(a).replace("(", "(  ").replace(")", "  )") for a in acts) + " ]"
    raise ValueError(f"unknown surface format {fmt!r}")


def script_text(plan: Plan) -> str:
    """One VirtualHome script line per action: ``[OPEN] <microwave> (297)``."""

    def arg(name: str) -> str:
        head, _, tail = name.rpartition(" (")
        return f"<{head}> ({tail}" if head and tail.endswith(")") and tail[:-1].isdigit() else f"<{name}>"

    return "\n".join(" ".join([f"[{a.name.upper()}]", *(arg(x) for x in a.args)]) for a in plan.actions)


PROSE_BEFORE = ("", "Here is the new plan:\n", "Plan: ", "New plan:\n\n", "Sure! The corrected plan is below.\n")
PROSE_AFTER = ("", "\nThis should work.", "\n\nThe block is located again before it is picked.", " Good luck!")
FENCES = (("", ""), ("```python\n", "\n```"), ("```json\n", "\n```"), ("```\n", "\n```"), ("````\n```python\n", "\n```\n````"))


@st.composite
def surface_forms(draw: st.DrawFn, plan: Plan) -> str:
    """``plan`` in a random surface format, fence and surrounding prose."""
    fmt = draw(st.sampled_from(SURFACE_FORMATS))
    open_fence, close_fence = draw(st.sampled_from(FENCES))
    before = draw(st.sampled_from(PROSE_BEFORE))
    after = draw(st.sampled_from(PROSE_AFTER))
    if fmt == "bare_done" and not close_fence and after and not after.startswith("\n"):
        after = "\n" + after.lstrip()  # "5. done Good luck!" is prose, not a bare done
    return f"{before}{open_fence}{surface_text(plan, fmt)}{close_fence}{after}"


_FRAGMENTS = st.sampled_from(
    [
        "locate(", "pick(", "place(", "done()", "'cyan block'", "\"red bowl\"", ")", "(", "[", "]", "{", "}",
        "```", "```python\n", ",", "\n", "1. ", "- ", "Step 2:", "[OPEN] <microwave> (297)", "<", ">",
        "{\"action\": ", "\"args\": [", "\\", "\u202e", "\u200b", "р", "__import__('os')", "lambda: 0",
        "place_on_top_of(", "done", "PICK(", "’", "“",
    ]
)


def model_outputs() -> st.SearchStrategy[str]:
    """Arbitrary text: plain unicode, or a shuffle of plan fragments and unicode."""
    return st.one_of(
        st.text(max_size=300),
        st.lists(st.one_of(_FRAGMENTS, st.text(max_size=8)), max_size=40).map("".join),
    )


# -- entries that are not actions ----------------------------------------------

LIST_FORMATS = ("numbered_dot", "numbered_paren", "step_colon", "bullets", "markdown_table", "lines",
                "canonical", "python_strings", "json_strings")
"""Formats whose plan is a list of entries (lines or bracket elements), for insertion properties."""
_BRACKETED = {"canonical", "python_strings", "json_strings"}
_JUNK_WORDS = ("pause", "wait", "STOP", "hmm", "ok", "then", "42", "the gripper is open now", "re-check the bowl",
               "Now the robot waits", "skip", "n/a", "TODO", "…", "¿qué?", "wait()", "pause(2)", "[STOP]", "[WAIT]")


def non_action_entries() -> st.SearchStrategy[str]:
    """One line of text that is not an action of the tabletop schema: words, sentences, unknown
    calls and unknown ``[VERBS]``. No ``:`` (a heading such as ``New plan:`` starts a new block by
    design) and no quotes or commas (so it stays one entry of a bracketed list)."""
    words = st.text(st.sampled_from(list("abcdefghijklmnopqrstuvwxyzABCXYZéß ")), min_size=1, max_size=20)
    no_arg = {w for w, canon in TABLETOP.action_names.items() if not TABLETOP.actions[canon].args}
    return st.one_of(st.sampled_from(_JUNK_WORDS), words).map(lambda s: " ".join(s.split())).filter(
        lambda s: bool(s) and s.lower().strip(" .") not in no_arg
    )


def _entries(plan: Plan, fmt: str) -> list[str]:
    if fmt == "python_strings":
        return [repr(render_action(a)) for a in plan.actions]
    if fmt == "json_strings":
        return [json.dumps(render_action(a)) for a in plan.actions]
    return [render_action(a) for a in plan.actions]


def list_text(plan: Plan, fmt: str) -> str:
    """``plan`` written as a list in ``fmt`` (one of ``LIST_FORMATS``)."""
    return _join(_entries(plan, fmt), fmt)


def _join(entries: list[str], fmt: str) -> str:
    if fmt in _BRACKETED:
        return "[" + ", ".join(entries) + "]"
    marks = {
        "numbered_dot": "{i}. {e}", "numbered_paren": "{i}) {e}", "step_colon": "Step {i}: {e}",
        "bullets": "- {e}", "markdown_table": "| {i} | {e} |", "lines": "{e}",
    }
    rows = [marks[fmt].format(i=i, e=e) for i, e in enumerate(entries, 1)]
    head = "| step | action |\n|---|---|\n" if fmt == "markdown_table" else ""
    return head + "\n".join(rows)


@st.composite
def plans_with_a_non_action_entry(draw: st.DrawFn, plan: Plan) -> tuple[str, int]:
    """``plan`` in a list format with one non-action entry inserted: (text, 0-based entry index).

    Marked and bracketed lists take the entry anywhere, before the first and after the
    last action included; plain lines take it between two actions (a line before or
    after plain lines reads as prose)."""
    fmt = draw(st.sampled_from(LIST_FORMATS))
    if fmt == "lines" and len(plan) < 2:
        fmt = "bullets"
    junk = draw(non_action_entries())
    entries = _entries(plan, fmt)
    low, high = (1, len(entries) - 1) if fmt == "lines" else (0, len(entries))
    at = draw(st.integers(low, max(low, high)))
    if fmt == "python_strings":
        junk = repr(junk)
    elif fmt == "json_strings":
        junk = json.dumps(junk)
    return _join(entries[:at] + [junk] + entries[at:], fmt), at


# -- answers with prose, headings, conditionals and stray action lines inserted -------

_PROSE_LINES = ("The cyan block fell next to the bowl.", "", "Let me think about this step by step.",
                "New plan:", "Plan:", "Here is what the robot should do:", "Steps:", "**Corrected plan**",
                "The gripper is empty now, so it must pick again.")
"""Inserted lines without actions (no heading names an old plan: such a block may be left out)."""
_ACTION_LINES = ("{a}", "Then {a}", "Step one: {a}.", "Next, {a}, {b}", "- {a}", "{a} {b}", "7. {a}")
_CONDITIONAL_LINES = ("assert('{o}' is held)", "else: {a}", "    else: {a}", "if not holding('{o}'):\n    {a}",
                      "assert(close to '{o}')\n    else: {a}", "elif '{o}' in hand:\n    {a}")


@st.composite
def answers_with_insertions(draw: st.DrawFn, plan: Plan) -> tuple[str, frozenset[Action]]:
    """``plan`` written as a list, with prose, headings, conditionals and action lines inserted
    between its lines: (text, every action the text writes out).

    Objects of inserted actions come from ``plan``'s own actions, so each of them would be
    a valid step; the parser must either read every one of them or refuse the answer."""
    fmt = draw(st.sampled_from(LIST_FORMATS))
    lines = list_text(plan, fmt).split("\n")
    written = set(plan.actions)
    pool = list(plan.actions)
    objects = sorted({arg for action in plan.actions for arg in action.args}) or ["cyan block"]
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(("prose", "action", "conditional")))
        a, b = draw(st.sampled_from(pool)), draw(st.sampled_from(pool))
        if kind == "prose":
            piece = draw(st.sampled_from(_PROSE_LINES))
        elif kind == "action":
            template = draw(st.sampled_from(_ACTION_LINES))
            piece = template.format(a=render_action(a), b=render_action(b))
            written |= {a, b} if "{b}" in template else {a}
        else:
            template = draw(st.sampled_from(_CONDITIONAL_LINES))
            piece = template.format(a=render_action(a), o=draw(st.sampled_from(objects)))
            written |= {a} if "{a}" in template else set()
        at = draw(st.integers(0, len(lines)))
        lines.insert(at, piece)
    return "\n".join(lines), frozenset(written)
