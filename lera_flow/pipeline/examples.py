"""Built-in example inputs for previewing prompts (``lera-flow render --example``).

Tabletop: the cyan block was dropped on the way to the red bowl; the camera
frame is a small schematic PNG drawn with Pillow. Any other environment: its
first task whose ground-truth plan fails, run in the simulator up to the failure. ``example_variables``
wires these inputs (and canned outputs of earlier stages) into one stage's
template variables, the way the runner would, without calling any model.
"""

from __future__ import annotations

import io
from functools import lru_cache
from typing import Any, Iterable

from lera_flow.errors import UsageError
from lera_flow.messages import Image
from lera_flow.pipeline.result import ReplanInputs
from lera_flow.pipeline.spec import Pipeline
from lera_flow.pipeline.wiring import agent_values, stage_variables
from lera_flow.schemas.plan import Action, Plan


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


def simulated_inputs(env_name: str) -> ReplanInputs:
    """Run ``env_name``'s tasks until a ground-truth action fails; the replan request at that point."""
    from lera_flow.envs import make_env

    env = make_env(env_name)
    try:
        for task in env.tasks():
            env.reset(task.task_id, 0)
            for index, action in enumerate(task.plan):
                if env.execute(action).success:
                    continue
                observation = env.observe(image=True)
                return ReplanInputs(
                    instruction=task.instruction,
                    image=observation.image,
                    observation=observation.text if getattr(env, "text_observations", False) else "",
                    executed_actions=Plan.of(task.plan.actions[:index]),
                    failed_action=action,
                    remaining_plan=Plan.of(task.plan.actions[index:]),
                    plan=task.plan,
                    objects=task.vocabulary,
                )
    finally:
        env.close()
    raise UsageError(f"no task of environment {env_name!r} fails without replanning; nothing to show")


def example_inputs(env: str = "tabletop") -> ReplanInputs:
    """The agent's side of the example replan request for ``env``."""
    if env != "tabletop":
        return simulated_inputs(env)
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
    pipeline: Pipeline, stage_id: str, *, env: str = "tabletop", search_path: Iterable[str] = ()
) -> dict[str, Any]:
    """Template variables for ``stage_id`` with the example inputs and canned earlier outputs."""
    stage = next(s for s in pipeline.stages if s.id == stage_id)
    schema = pipeline.spec.action_schema
    if env != "tabletop":
        from lera_flow.envs import get_entry

        schema = get_entry(env).action_schema  # plans must be in the environment's language
    from lera_flow.schemas.action_schema import load_action_schema
    from lera_flow.schemas.calls import render_calls

    inputs = example_inputs(env)
    loaded = load_action_schema(schema, tuple(search_path))
    agent = agent_values(inputs, **loaded.prompt_texts(), action_calls=render_calls(loaded, inputs.objects))
    outputs: dict[str, Any] = {}
    for other in pipeline.stages:
        if other.spec.output == "plan":
            outputs[other.id] = _PLAN
        else:
            outputs[other.id] = _STAGE_OUTPUTS.get(other.spec.name, f"(example output of stage {other.id!r})")
    return stage_variables(stage, agent, outputs)
