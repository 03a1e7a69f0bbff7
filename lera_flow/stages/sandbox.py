"""The sandbox stage templates render in: Jinja2's immutable sandbox plus bounds.

A template may not make a prompt larger than ``MAX_RENDER_CHARS``, loop more
than ``MAX_LOOP_STEPS`` times in one render, or render for longer than
``RENDER_TIME_LIMIT_S``. Loops are bounded by rewriting every ``{% for %}``'s
iterable through a per-render ``LoopGuard`` (no threads, no tracing); string
and list products, powers, filters and method calls are checked before they
run, so no single C call can build a huge value. Compiling and checking
templates is ``lera_flow.stages.templates``.
"""

from __future__ import annotations

import functools
import time
from typing import Any, Callable, Iterable, Iterator

from jinja2 import StrictUndefined, nodes
from jinja2.sandbox import ImmutableSandboxedEnvironment

MAX_RENDER_CHARS = 1_000_000
"""Largest rendered prompt text (about 250k tokens: beyond any model's context)."""
MAX_LOOP_STEPS = 200_000
"""Loop iterations allowed in one render, over every ``{% for %}`` together."""
RENDER_TIME_LIMIT_S = 2.0
"""Wall time allowed for one render (a real stage renders in well under 1 ms)."""
MAX_POWER_BITS = 100_000
"""Largest integer a ``**`` may produce (about 30,000 digits)."""
GUARD_NAME = "lera_loop_guard__"
"""Name the rewritten loops call; not a stage input, so no template can use it."""


class RenderLimitExceeded(Exception):
    """A render went past one of the bounds (turned into a ``TemplateError`` by the caller)."""


class LoopGuard:
    """Counts loop steps and watches the clock for one render."""

    __slots__ = ("steps", "deadline")

    def __init__(self, time_limit_s: float = RENDER_TIME_LIMIT_S) -> None:
        self.steps = 0
        self.deadline = time.monotonic() + time_limit_s

    def __call__(self, iterable: Iterable[Any]) -> Iterator[Any]:
        for item in iterable:
            self.steps += 1
            if self.steps > MAX_LOOP_STEPS:
                raise RenderLimitExceeded(f"the template looped more than {MAX_LOOP_STEPS:,} times")
            if not self.steps & 1023 and time.monotonic() > self.deadline:
                raise RenderLimitExceeded(f"rendering took longer than {RENDER_TIME_LIMIT_S:g} s")
            yield item

    def check_time(self) -> None:
        if time.monotonic() > self.deadline:
            raise RenderLimitExceeded(f"rendering took longer than {RENDER_TIME_LIMIT_S:g} s")


def guard_loops(ast: nodes.Template) -> nodes.Template:
    """Rewrite each ``{% for x in it %}`` to ``{% for x in lera_loop_guard__(it) %}`` (in place)."""
    for loop in ast.find_all(nodes.For):
        loop.iter = nodes.Call(
            nodes.Name(GUARD_NAME, "load", lineno=loop.lineno), [loop.iter], [], None, None,
            lineno=loop.lineno,
        )
    return ast


def _size(value: Any) -> int:
    return len(value) if isinstance(value, (str, bytes, list, tuple)) else 0


def _check_size(value: Any, what: str) -> Any:
    if _size(value) > MAX_RENDER_CHARS:
        raise RenderLimitExceeded(f"{what} would be longer than {MAX_RENDER_CHARS:,}")
    return value


def _check_int_arguments(args: tuple[Any, ...], kwargs: dict[str, Any], what: str) -> None:
    for value in (*args, *kwargs.values()):
        if isinstance(value, int) and not isinstance(value, bool) and abs(value) > MAX_RENDER_CHARS:
            raise RenderLimitExceeded(f"{what} was given {value:,}, over the limit of {MAX_RENDER_CHARS:,}")


def _estimate(name: str, args: tuple[Any, ...]) -> int:
    """An upper bound of the result size of the filters that can amplify their input."""
    if name == "join" and args:
        items = list(args[0]) if not isinstance(args[0], (str, list, tuple)) else args[0]
        separator = args[1] if len(args) > 1 and isinstance(args[1], str) else ""
        return sum(len(str(i)) for i in items) + len(separator) * max(0, len(items) - 1)
    if name == "replace" and len(args) >= 3 and all(isinstance(a, str) for a in args[:3]):
        text, old, new = args[:3]
        return len(text) + (text.count(old) if old else len(text) + 1) * len(new)
    return 0


def _bounded_filter(name: str, function: Callable[..., Any]) -> Callable[..., Any]:
    passes_first = getattr(function, "jinja_pass_arg", None) is not None  # env or context first

    @functools.wraps(function)  # keeps jinja_pass_arg, so Jinja passes the same arguments
    def bounded(*args: Any, **kwargs: Any) -> Any:
        plain = args[1:] if passes_first else args
        _check_int_arguments(plain[1:], kwargs, f"the filter {name!r}")
        if _estimate(name, plain) > MAX_RENDER_CHARS:
            raise RenderLimitExceeded(f"the filter {name!r} would make a value longer than {MAX_RENDER_CHARS:,}")
        return _check_size(function(*args, **kwargs), f"the result of the filter {name!r}")

    return bounded


class BoundedSandbox(ImmutableSandboxedEnvironment):
    """``ImmutableSandboxedEnvironment`` whose products, powers, calls and filters are bounded."""

    intercepted_binops = frozenset({"*", "**"})

    def call_binop(self, context: Any, operator: str, left: Any, right: Any) -> Any:
        if operator == "*":
            for seq, count in ((left, right), (right, left)):
                if _size(seq) and isinstance(count, int) and _size(seq) * count > MAX_RENDER_CHARS:
                    raise RenderLimitExceeded(f"a product would be longer than {MAX_RENDER_CHARS:,}")
        elif isinstance(left, int) and isinstance(right, int) and right > 0:
            if max(left.bit_length(), 1) * right > MAX_POWER_BITS:
                raise RenderLimitExceeded(f"a power would have more than {MAX_POWER_BITS:,} bits")
        return super().call_binop(context, operator, left, right)

    def call(__self, __context: Any, __obj: Any, *args: Any, **kwargs: Any) -> Any:  # noqa: N805
        _check_int_arguments(args, kwargs, f"the call {getattr(__obj, '__name__', 'of a function')!r}")
        return _check_size(super().call(__context, __obj, *args, **kwargs), "a call's result")


def make_sandbox(finalize: Callable[[Any], Any], filters: dict[str, Callable[..., Any]]) -> BoundedSandbox:
    """The one environment every stage template and re-ask template compiles in."""
    env = BoundedSandbox(
        undefined=StrictUndefined,
        autoescape=False,
        trim_blocks=True,
        lstrip_blocks=True,
        finalize=finalize,
    )
    env.filters.update(filters)
    for name, function in list(env.filters.items()):
        env.filters[name] = _bounded_filter(name, function)
    return env


def collect(chunks: Iterable[str], guard: LoopGuard) -> str:
    """Join rendered chunks, stopping as soon as the text passes ``MAX_RENDER_CHARS``."""
    out: list[str] = []
    total = 0
    for chunk in chunks:
        total += len(chunk)
        if total > MAX_RENDER_CHARS:
            raise RenderLimitExceeded(f"the rendered prompt is longer than {MAX_RENDER_CHARS:,} characters")
        out.append(chunk)
    guard.check_time()
    return "".join(out)
