"""The schematic picture: a labelled PNG drawn from the graph, which changes with the state."""

from __future__ import annotations

import io

from PIL import Image as PILImage

from lera_flow.envs.virtualhome.schematic import HEIGHT, SCHEMATIC_LABEL, WIDTH


def test_it_is_a_labelled_png_of_the_documented_size(vh_env) -> None:
    vh_env.reset(1, 0)
    image = vh_env.observe(image=True).image
    assert image.label == SCHEMATIC_LABEL == "schematic, not a camera image"
    picture = PILImage.open(io.BytesIO(image.png))
    assert picture.format == "PNG" and picture.size == (WIDTH, HEIGHT)
    # the title band (where the label is written) has light text on a dark band
    band = picture.convert("L").crop((0, 0, WIDTH, 28))
    low, high = band.getextrema()
    assert low < 60 and high > 200


def test_it_is_deterministic_and_follows_the_state(vh_env) -> None:
    task = vh_env.reset(1, 0)
    first = vh_env.observe(image=True).image
    assert vh_env.observe(image=True).image.sha256 == first.sha256
    for action in task.plan[:4]:  # the microwave ends up open, the bacon held
        vh_env.execute(action)
    assert vh_env.observe(image=True).image.sha256 != first.sha256
