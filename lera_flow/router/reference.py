"""The ``reference`` provider: an offline, deterministic replanner with privileged state.

It reads the environment's ``ReferenceHints`` (a correct plan for the remaining
goal, true facts, what went wrong) from the request and answers each stage in
the format that stage expects: a scene description for Look, an explanation
for Explain, and for a ``plan`` stage the correct plan in the Replan stage's
text format, so the runner's parser runs on it. It is not a VLM.
"""

from __future__ import annotations

from lera_flow.errors import UsageError
from lera_flow.messages import ReferenceHints
from lera_flow.router.model_ref import REFERENCE_LABEL, model_ref
from lera_flow.router.request import CompletionRequest, ProviderReply

__all__ = ["REFERENCE_LABEL", "ReferenceProvider", "is_reference", "make_reference"]


def is_reference(model: str | None) -> bool:
    return model is not None and model_ref(model).is_reference


def make_reference(settings: object = None) -> "ReferenceProvider":
    """The ``lera_flow.providers`` entry of ``reference``."""
    return ReferenceProvider()


class ReferenceProvider:
    """Answers from the request's privileged context; refuses (``UsageError``) without one."""

    cacheable = True
    local = True
    privileged = True

    def complete(self, request: CompletionRequest, *, provider: str = "reference") -> ProviderReply:
        hints = request.privileged.hints() if request.privileged is not None else None
        if hints is None:
            raise UsageError(
                f"stage {request.stage!r}: the reference provider needs the environment's "
                "privileged state (ReferenceHints) and got none; run it through an environment, "
                "pass hints=... to lera_flow.replan, or give `lera-flow replan` a --hints FILE"
            )
        if request.output == "plan":
            text = self._plan_text(request, hints)
        elif "look" in request.stage_spec:
            text = look_answer(hints)
        elif "explain" in request.stage_spec:
            text = explain_answer(hints)
        else:
            text = generic_answer(hints)
        return ProviderReply(text=text, model_id=REFERENCE_LABEL, cost_usd=0.0)

    @staticmethod
    def _plan_text(request: CompletionRequest, hints: ReferenceHints) -> str:
        """The Replan output format (``render_plan``): the hints' actions are rendered already."""
        return "[" + ", ".join(hints.plan) + "]"


def _facts(hints: ReferenceHints) -> str:
    return " ".join(_sentence(f) for f in hints.facts) or "Nothing unusual is visible."


def _sentence(text: str) -> str:
    text = text.strip()
    return text if text.endswith((".", "!", "?")) else text + "."


def look_answer(hints: ReferenceHints) -> str:
    lines = [f"Scene: {_facts(hints)}"]
    if hints.failure:
        lines.append(f"Possible reason for the failure: {_sentence(hints.failure)}")
    return "\n".join(lines)


def explain_answer(hints: ReferenceHints) -> str:
    lines = []
    if hints.failure:
        lines.append(f"What went wrong: {_sentence(hints.failure)}")
    lines.append(f"Current state: {_facts(hints)}")
    lines.append("Corrected plan, each object located before it is picked or placed on:")
    lines += [f"{i}. {action}" for i, action in enumerate(hints.plan, start=1)]
    return "\n".join(lines)


def generic_answer(hints: ReferenceHints) -> str:
    text = _facts(hints)
    if hints.failure:
        text += f" {_sentence(hints.failure)}"
    return text
