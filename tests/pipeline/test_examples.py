"""The built-in example renders for every stage of every shipped pipeline."""

from __future__ import annotations

import pytest

from lera_flow.messages import ImagePart
from lera_flow.pipeline.examples import example_image, example_inputs, example_variables
from lera_flow.pipeline.loader import load_pipeline
from lera_flow.stages.render import render_stage

PIPELINES = ["lera", "lra", "era", "ra", "baseline"]


def test_example_image_is_a_240_pixel_png() -> None:
    from PIL import Image as PILImage
    import io

    with PILImage.open(io.BytesIO(example_image().png)) as img:
        assert img.format == "PNG" and img.size == (240, 240)


def test_example_failure_is_the_first_remaining_action() -> None:
    inputs = example_inputs()
    assert inputs.remaining_plan[0] == inputs.failed_action
    assert list(inputs.executed_actions) + list(inputs.remaining_plan) == list(inputs.plan)


@pytest.mark.parametrize("name", PIPELINES)
def test_every_stage_renders_and_images_reach_only_image_stages(name: str) -> None:
    pipeline = load_pipeline(name)
    for stage in pipeline.stages:
        messages = render_stage(stage.spec, example_variables(pipeline, stage.id), stage_id=stage.id)
        has_image = any(isinstance(p, ImagePart) for m in messages for p in m.content)
        assert has_image is ("input.image" in stage.node.inputs.values()), (name, stage.id)
        assert messages[-1].role == "user"
