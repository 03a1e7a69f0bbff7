"""Chat messages exchanged between stages and the router.

A rendered stage is a list of ``ChatMessage``; each message holds text parts
and image parts. Images stay separate parts (never pasted into text) so the
router can send them as data URLs and the cache can key them by hash.
This module only defines the values; rendering lives in ``lera_flow.stages``
and provider formats in ``lera_flow.router``.
"""

from __future__ import annotations

import base64
import hashlib
import threading
from functools import cached_property
from typing import Annotated, Callable, Literal, Union

from pydantic import BaseModel, ConfigDict, Field


class Image(BaseModel):
    """A PNG image, by value. ``label`` says what it is (e.g. a schematic)."""

    model_config = ConfigDict(frozen=True)

    png: bytes = Field(repr=False)
    label: str = "camera frame"

    @cached_property
    def sha256(self) -> str:
        return hashlib.sha256(self.png).hexdigest()

    def data_url(self) -> str:
        return "data:image/png;base64," + base64.b64encode(self.png).decode("ascii")


class TextPart(BaseModel):
    model_config = ConfigDict(frozen=True)

    type: Literal["text"] = "text"
    text: str


class ImagePart(BaseModel):
    model_config = ConfigDict(frozen=True)

    type: Literal["image"] = "image"
    image: Image


ContentPart = Annotated[Union[TextPart, ImagePart], Field(discriminator="type")]


class ChatMessage(BaseModel):
    """One chat message: a role and its ordered content parts."""

    model_config = ConfigDict(frozen=True)

    role: Literal["system", "user", "assistant"]
    content: tuple[ContentPart, ...]

    @property
    def text(self) -> str:
        """The text parts joined (images left out)."""
        return "".join(p.text for p in self.content if isinstance(p, TextPart))

    @property
    def images(self) -> tuple[Image, ...]:
        return tuple(p.image for p in self.content if isinstance(p, ImagePart))

    @classmethod
    def of_text(cls, role: Literal["system", "user", "assistant"], text: str) -> "ChatMessage":
        return cls(role=role, content=(TextPart(text=text),))


class Decoding(BaseModel):
    """Decoding settings for one model call."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    temperature: float | None = Field(0.0, ge=0.0, le=2.0)
    """None sends no temperature: the provider's default (as the official LERa prompts ran)."""
    max_tokens: int = Field(512, ge=1, le=32768)
    top_p: float | None = Field(None, gt=0.0, le=1.0)
    seed: int | None = None


class ReferenceHints(BaseModel):
    """Privileged ground truth for the ``reference`` provider only.

    The environment fills it from its true state; the router hands it to the
    ``reference`` provider and drops it for every real provider. It is never
    rendered into a prompt.
    """

    model_config = ConfigDict(frozen=True)

    plan: tuple[str, ...]
    """A correct plan for the remaining goal, each action as ``render_action`` gives it."""
    facts: tuple[str, ...] = ()
    """Short true statements about the scene (used for Look/Explain answers)."""
    failure: str = ""
    """What really went wrong, in one sentence."""


class PrivilegedContext:
    """The environment's privileged truth at one replan, opaque to everything that carries it.

    The agent always hands one to the pipeline; the runner and the router pass it
    along without looking; only a provider marked ``privileged`` (the built-in
    ``reference``) calls ``hints()``, which computes them on first use, so a run
    with a real model never pays for them and no real provider ever sees them.
    """

    __slots__ = ("_compute", "_hints", "_lock")

    def __init__(self, compute: Callable[[], ReferenceHints]) -> None:
        self._compute = compute
        self._hints: ReferenceHints | None = None
        self._lock = threading.Lock()

    @classmethod
    def of(cls, hints: ReferenceHints) -> "PrivilegedContext":
        """A context whose hints are already known (a ``--hints`` file, a test)."""
        context = cls(lambda: hints)
        context._hints = hints
        return context

    def hints(self) -> ReferenceHints:
        with self._lock:
            if self._hints is None:
                self._hints = self._compute()
            return self._hints

    def __repr__(self) -> str:
        return "PrivilegedContext(<opaque>)"
