"""Cache keys: what changes a key and what never enters it."""

from __future__ import annotations

from lera_flow.cache.keys import canonical_messages, messages_digest, request_key
from lera_flow.messages import Decoding, ReferenceHints
from tests.router.builders import PNG, request


def key_of(req, provider: str = "openai", hints=None) -> str:  # type: ignore[no-untyped-def]
    return request_key(
        provider=provider,
        model=req.model,
        messages=req.messages,
        decoding=req.decoding.model_dump(),
        template_hash=req.template_hash,
        schema_hash=req.schema_hash,
        hints=hints,
    )


def test_key_is_stable_and_hex() -> None:
    a, b = key_of(request(with_image=True)), key_of(request(with_image=True))
    assert a == b and len(a) == 64 and int(a, 16) >= 0


def test_one_image_byte_changes_the_key() -> None:
    changed = PNG[:-5] + bytes([PNG[-5] ^ 1]) + PNG[-4:]
    assert key_of(request(with_image=True)) != key_of(request(with_image=True, png=changed))


def test_images_enter_by_hash_only() -> None:
    parts = canonical_messages(request(with_image=True).messages)[1][1]
    assert parts[1][0] == "image" and len(parts[1][1]) == 64
    assert "base64" not in str(parts)


def test_every_component_changes_the_key() -> None:
    base = key_of(request())
    assert key_of(request(text="other")) != base
    assert key_of(request(model="openai/other")) != base
    assert key_of(request(), provider="gemini") != base
    assert key_of(request(template_hash="u" * 64)) != base
    assert key_of(request(schema_hash="v" * 64)) != base
    assert key_of(request(decoding=Decoding(temperature=0.5))) != base
    assert key_of(request(), hints=ReferenceHints(plan=("done()",))) != base


def test_messages_digest_tracks_content() -> None:
    assert messages_digest(request().messages) == messages_digest(request().messages)
    assert messages_digest(request().messages) != messages_digest(request(text="x").messages)


def test_a_draw_is_its_own_call_and_the_first_keeps_its_key() -> None:
    parts = dict(provider="openai", model="openai/m", messages=request().messages, decoding={},
                 template_hash="t", schema_hash="s")
    first = request_key(**parts)
    assert request_key(**parts, draw=0) == first  # a stage without samples keeps its keys
    draws = {request_key(**parts, draw=d) for d in range(1, 6)}
    assert len(draws) == 5 and first not in draws
