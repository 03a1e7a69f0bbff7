"""``lera-flow render PIPELINE --stage NAME --example``: preview a stage's messages.

Renders the stage with the built-in example inputs (``lera_flow.pipeline.examples``)
and prints every message exactly as it would be sent, with each image part
summarised as ``[image: 240x240 PNG, sha256 ab12…]``. No model is called.
"""

from __future__ import annotations

import argparse
import struct

from lera_flow.errors import UsageError
from lera_flow.lookup import find_named
from lera_flow.messages import ChatMessage, Image, ImagePart


def png_size(png: bytes) -> tuple[int, int] | None:
    """Width and height from a PNG's IHDR chunk (None if it is not a PNG)."""
    if len(png) < 24 or not png.startswith(b"\x89PNG\r\n\x1a\n") or png[12:16] != b"IHDR":
        return None
    width, height = struct.unpack(">II", png[16:24])
    return width, height


def summarise_image(image: Image) -> str:
    size = png_size(image.png)
    shape = f"{size[0]}x{size[1]} PNG" if size else f"{len(image.png)} bytes, not PNG"
    return f"[image: {shape}, sha256 {image.sha256[:12]}…, {image.label}]"


def format_messages(messages: tuple[ChatMessage, ...]) -> str:
    """Messages as text, one ``--- role ---`` header each, images summarised."""
    blocks = []
    for message in messages:
        body = "".join(
            summarise_image(p.image) if isinstance(p, ImagePart) else p.text
            for p in message.content
        )
        blocks.append(f"--- {message.role} ---\n{body.strip()}")
    return "\n\n".join(blocks)


def main(args: argparse.Namespace) -> int:
    from lera_flow.pipeline.examples import example_messages
    from lera_flow.pipeline.loader import load_pipeline

    pipeline = load_pipeline(args.pipeline, search_path=args.search_path, overrides=args.overrides)
    stage = find_named("stage", args.stage, {s.id: s for s in pipeline.stages},
                       problem=f"pipeline {pipeline.name!r} has no stage {args.stage!r}")
    if not args.example:
        raise UsageError("render needs --example: the built-in example is the only input source for now")
    inputs, action_schema = None, None
    if args.env != "tabletop":  # a request from that simulator, in its action language
        from lera_flow.envs import get_entry
        from lera_flow.envs.examples import failure_inputs

        inputs, action_schema = failure_inputs(args.env), get_entry(args.env).action_schema
    messages = example_messages(pipeline, stage.id, inputs=inputs, action_schema=action_schema,
                                search_path=args.search_path)
    print(f"# pipeline {pipeline.name}, stage {stage.id} (spec {stage.spec.name}), "
          f"model {stage.model or '(the run model)'}, {len(messages)} message(s)")
    if stage.vote is not None:
        print(f"# sent {stage.samples} times (samples: {stage.samples}, each its own call); vote: {stage.vote}")
    print(format_messages(messages))
    return 0
