"""litellm's per-call work that lera-flow does not use, switched off inside its own calls.

In ``quiet_call()`` litellm neither prices the response nor builds its success log, unless
a litellm callback is configured; ``call_cost`` then prices the call once, by litellm's own
cost function, remembering the models it cannot price. Not for retries, errors or transport.
"""

from __future__ import annotations

import contextvars
import threading
from contextlib import contextmanager
from typing import Any, Iterator

_QUIET: contextvars.ContextVar[bool] = contextvars.ContextVar("lera_flow_quiet_litellm", default=False)
_INSTALL_LOCK = threading.Lock()
_installed: bool | None = None
"""Whether ``install`` wrapped litellm's methods (None: not tried yet)."""
_UNPRICED: set[str] = set()
"""Models litellm's cost function refused once: the cost map is local, so it refuses them always."""


def install(litellm: Any) -> bool:
    """Wrap litellm's ``Logging.response_cost_calculator`` and ``Logging.success_handler`` so that
    they do nothing inside ``quiet_call()``; False (and litellm untouched) when this litellm has
    no such methods."""
    global _installed
    with _INSTALL_LOCK:
        if _installed is None:
            try:
                from litellm.litellm_core_utils.litellm_logging import Logging
            except ImportError:
                Logging = None
            names = ("response_cost_calculator", "success_handler")
            _installed = Logging is not None and all(callable(getattr(Logging, name, None)) for name in names)
            if _installed:
                for name in names:
                    setattr(Logging, name, _skipped_when_quiet(litellm, getattr(Logging, name)))
        return _installed


def _skipped_when_quiet(litellm: Any, method: Any) -> Any:
    def wrapper(self: Any, *args: Any, **kwargs: Any) -> Any:
        if _QUIET.get() and not listened(litellm):
            return None
        return method(self, *args, **kwargs)

    wrapper.__wrapped__ = method  # type: ignore[attr-defined]
    wrapper.__name__ = getattr(method, "__name__", "wrapper")
    return wrapper


_CALLBACK_LISTS = ("callbacks", "success_callback", "_async_success_callback", "input_callback", "service_callback")


def listened(litellm: Any) -> bool:
    """Whether a litellm callback is configured (someone reads its logs and costs). litellm's
    own ``"cache"`` entry counts only while a litellm cache is set: building a ``litellm.Cache``
    leaves that entry in the lists for good, even after the cache is gone."""
    inert = {"cache"} if getattr(litellm, "cache", None) is None else set()
    return any(not (isinstance(callback, str) and callback in inert)
               for name in _CALLBACK_LISTS for callback in (getattr(litellm, name, None) or ()))


def is_quiet(litellm: Any) -> bool:
    """True inside ``quiet_call()`` when nobody listens to litellm's logs."""
    return _QUIET.get() and not listened(litellm)


@contextmanager
def quiet_call() -> Iterator[None]:
    """litellm calls made in this block (and the log tasks they start) skip litellm's pricing and log."""
    token = _QUIET.set(True)
    try:
        yield
    finally:
        _QUIET.reset(token)


def call_cost(litellm: Any, response: Any, model: str) -> float | None:
    """The call's cost in USD, priced once; None when litellm cannot price ``model``.

    Outside a quiet call litellm priced the response as it logged it (``_hidden_params``);
    inside one, litellm's own cost function runs here, and a model it refuses while the
    response has its usage is remembered, so a local model is looked up only once."""
    hidden = getattr(response, "_hidden_params", None)
    if not is_quiet(litellm) and isinstance(hidden, dict) and "response_cost" in hidden:
        cost = hidden["response_cost"]
        return float(cost) if isinstance(cost, (int, float)) else None
    if model in _UNPRICED:
        return None
    try:
        return float(litellm.completion_cost(completion_response=response, model=model))
    except Exception:  # noqa: BLE001 - litellm raises for models missing from its cost map
        if getattr(getattr(response, "usage", None), "prompt_tokens", None) is not None:
            _UNPRICED.add(model)
        return None
