"""Whether a model sees images: the user's ``vision`` setting first, then litellm's list.

``sees_images(model, overrides)`` is True, False or None (unknown: litellm's
list does not have the model). ``check_vision(stages, overrides)`` (and
``pipeline_vision`` for a loaded pipeline) names every stage that sends images
to a model not known to see them, before any call.
"""

from __future__ import annotations

from typing import Any, Iterable, Mapping

from lera_flow.router.families import asks_its_server
from lera_flow.router.model_ref import model_ref


def sees_images(model: str, overrides: Mapping[str, bool]) -> bool | None:
    """``overrides[model]`` if given; True for the in-process providers; else litellm's word
    (None when litellm does not know the model)."""
    if model in overrides:
        return overrides[model]
    if model_ref(model).in_process:
        return True
    if asks_its_server(model_ref(model).provider):
        return None  # litellm would ask the server (localhost:11434) before the run: unknown instead
    from lera_flow.router.litellm_provider import import_litellm

    litellm = import_litellm()
    try:
        litellm.get_model_info(model)
    except Exception:  # noqa: BLE001 - litellm raises for a model missing from its map
        return None
    try:
        return bool(litellm.supports_vision(model=model))
    except Exception:  # noqa: BLE001
        return None


def check_vision(stages: Iterable[tuple[str, str]], overrides: Mapping[str, bool]) -> tuple[dict[str, bool | None], list[str]]:
    """For (stage, model) pairs that send images: each model's answer, and one warning line
    per stage whose model is not known to see images."""
    answers: dict[str, bool | None] = {}
    warnings: list[str] = []
    for stage, model in stages:
        if model not in answers:
            answers[model] = sees_images(model, overrides)
        seen = answers[model]
        if seen is True:
            continue
        if model in overrides:
            warnings.append(f"stage {stage!r} sends images to {model}, which does not see them (vision: false)")
            continue
        why = "is not a vision model in litellm's list" if seen is False else "is not known to see images"
        warnings.append(f"stage {stage!r} sends images to {model}, which {why}; it would answer blind. "
                        f"If it does see them: --vision {model}=true (or vision: in the pipeline file)")
    return answers, warnings


def pipeline_vision(pipeline: Any, overrides: Mapping[str, bool]) -> tuple[dict[str, bool | None], list[str]]:
    """``check_vision`` for a loaded pipeline's image stages: its file's ``vision`` mapping,
    then ``overrides`` (``--vision``), then litellm's list."""
    stages = [(s.id, s.model) for s in pipeline.stages if s.sends_images and s.model]
    return check_vision(stages, {**pipeline.spec.vision, **overrides})
