"""Small builders of ``CompletionRequest``s shared by the router and cache tests."""

from __future__ import annotations

from lera_flow.messages import ChatMessage, Decoding, Image, ImagePart, PrivilegedContext, ReferenceHints, TextPart
from lera_flow.router.request import CompletionRequest

PNG = (
    b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\x00\x00\x00\x01\x00\x00\x00\x01\x08\x02\x00\x00\x00"
    b"\x90wS\xde\x00\x00\x00\x0cIDATx\x9cc\xf8\xcf\xc0\x00\x00\x03\x01\x01\x00\xc9\xfe\x92\xef"
    b"\x00\x00\x00\x00IEND\xaeB`\x82"
)


def image(png: bytes = PNG) -> Image:
    return Image(png=png)


def request(
    model: str = "openai/fake-vlm",
    *,
    text: str = "Describe the scene.",
    with_image: bool = False,
    png: bytes = PNG,
    stage: str = "look",
    stage_spec: str = "look",
    output: str = "text",
    template_hash: str = "t" * 64,
    schema_hash: str = "s" * 64,
    hints: ReferenceHints | None = None,
    decoding: Decoding = Decoding(),
) -> CompletionRequest:
    content: list = [TextPart(text=text)]
    if with_image:
        content.append(ImagePart(image=image(png)))
    return CompletionRequest(
        stage=stage,
        stage_spec=stage_spec,
        output=output,  # type: ignore[arg-type]
        model=model,
        messages=(ChatMessage.of_text("system", "You help a robot."), ChatMessage(role="user", content=tuple(content))),
        decoding=decoding,
        template_hash=template_hash,
        schema_hash=schema_hash,
        privileged=PrivilegedContext.of(hints) if hints is not None else None,
    )
