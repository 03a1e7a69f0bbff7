"""Built-in example inputs for previewing prompts (``lera-flow render --example``).

The built-in example is the tabletop's: the cyan block was dropped on the way
to the red bowl; the camera frame is a small schematic PNG drawn with Pillow.
(Another environment's example comes from its simulator:
``lera_flow.envs.examples.failure_inputs``.) ``example_variables`` wires inputs
(and canned outputs of earlier stages) into one stage's template variables, the
way the runner would, without calling any model; ``example_messages`` renders
them, for ``render`` and ``validate`` alike.
"""

from __future__ import annotations

import io
from functools import lru_cache
from typing import Any, Iterable

from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.messages import ChatMessage, Image
from lera_flow.pipeline.pipeline_spec import Pipeline
from lera_flow.pipeline.result import ReplanInputs
from lera_flow.pipeline.wiring import agent_values, stage_variables


_PLAN = Plan.of(
    [
        Action.of("locate", "cyan block"),
        Action.of("pick", "cyan block"),
        Action.of("locate", "red bowl"),
        Action.of("place", "red bowl"),
        Action.of("done"),
    ]
)

_STAGE_OUTPUTS = {
    "look": (
        "The gripper is open and empty, above the red bowl. The cyan block lies on the "
        "table between its start position and the bowl; the red bowl is empty.\n"
        "Possible reasons: 1. the block slipped out of the gripper while it was carried; "
        "2. the grasp was weak. Recovery: locate the cyan block again and pick it."
    ),
    "explain": (
        "The cyan block was dropped on the way to the bowl, so the place failed.\n"
        "1. locate('cyan block') - its position changed when it fell.\n"
        "2. pick('cyan block') - grasp it again.\n"
        "3. locate('red bowl') - find the target before placing.\n"
        "4. place('red bowl') - finish the task.\n"
        "5. done() - the goal is reached."
    ),
}

@lru_cache(maxsize=1)
def example_image() -> Image:
    """A 240x240 schematic frame: table, red bowl, and the dropped cyan block."""
    from PIL import Image as PILImage
    from PIL import ImageDraw

    canvas = PILImage.new("RGB", (240, 240), (196, 164, 120))
    draw = ImageDraw.Draw(canvas)
    draw.ellipse((140, 120, 210, 170), fill=(170, 30, 30), outline=(110, 10, 10), width=4)
    draw.rectangle((70, 150, 92, 172), fill=(40, 200, 210), outline=(20, 120, 130))
    draw.rectangle((150, 20, 180, 100), fill=(150, 150, 155))
    draw.rectangle((140, 100, 190, 112), fill=(90, 90, 95))
    buf = io.BytesIO()
    canvas.save(buf, format="PNG")
    return Image(png=buf.getvalue(), label="camera frame (example)")


def example_inputs() -> ReplanInputs:
    """The agent's side of the tabletop example replan request (the dropped cyan block)."""
    return ReplanInputs(
        instruction="put the cyan block in the red bowl",
        image=example_image(),
        images=(example_image(),),
        executed_actions=Plan.of(_PLAN.actions[:3]),
        failed_action=_PLAN[3],
        remaining_plan=Plan.of(_PLAN.actions[3:]),
        plan=_PLAN,
        objects=("cyan block", "gray block", "pink block", "brown block", "red bowl"),
    )


def example_variables(
    pipeline: Pipeline,
    stage_id: str,
    *,
    inputs: ReplanInputs | None = None,
    action_schema: str | None = None,
    search_path: Iterable[str] = (),
) -> dict[str, Any]:
    """Template variables for ``stage_id`` with ``inputs`` (default: the tabletop example) and
    canned earlier outputs; ``action_schema`` (default: the pipeline's) renders the schema texts."""
    from lera_flow.action_schemas.calls import render_calls
    from lera_flow.action_schemas.prompting import prompt_texts
    from lera_flow.action_schemas.schema_file import load_action_schema

    stage = next(s for s in pipeline.stages if s.id == stage_id)
    inputs = inputs if inputs is not None else example_inputs()
    loaded = load_action_schema(action_schema or pipeline.spec.action_schema, tuple(search_path))
    agent = agent_values(inputs, **prompt_texts(loaded), action_calls=render_calls(loaded, inputs.objects))
    outputs: dict[str, Any] = {}
    for other in pipeline.stages:
        if other.spec.output == "plan":
            outputs[other.id] = _PLAN
        else:
            outputs[other.id] = _STAGE_OUTPUTS.get(other.spec.name, f"(example output of stage {other.id!r})")
    return stage_variables(stage, agent, outputs)


EXAMPLE_ACTION_SCHEMA = "tabletop"
"""The action schema the built-in example's objects and plans belong to."""


def example_messages(
    pipeline: Pipeline,
    stage_id: str,
    *,
    inputs: ReplanInputs | None = None,
    action_schema: str | None = None,
    search_path: Iterable[str] = (),
) -> tuple[ChatMessage, ...]:
    """The messages ``stage_id`` sends for the example (``example_variables``): what
    ``lera-flow render --example`` prints, and what ``validate`` renders; raises ``TemplateError``."""
    from lera_flow.stages.render import render_stage

    stage = next(s for s in pipeline.stages if s.id == stage_id)
    variables = example_variables(pipeline, stage_id, inputs=inputs, action_schema=action_schema,
                                  search_path=search_path)
    return render_stage(stage.spec, variables, stage_id=stage.id)


def check_example_renders(pipeline: Pipeline, search_path: Iterable[str] = ()) -> None:
    """Render every stage of ``pipeline`` with the built-in example, as ``render --example`` does,
    when its plans are the example's (``EXAMPLE_ACTION_SCHEMA``); the first refusal is raised."""
    if pipeline.spec.action_schema != EXAMPLE_ACTION_SCHEMA:
        return
    for stage in pipeline.stages:
        example_messages(pipeline, stage.id, search_path=tuple(search_path))
