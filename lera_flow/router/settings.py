"""Router settings: the knobs of every model call, as one pydantic value.

``RouterSettings`` holds the run's default model, ``api_base``, timeout,
retries and backoff, the per-provider concurrency limit, the budget and the
cache choice. ``from_args`` reads them from the CLI's common model options.
The API key is a ``SecretStr``: never printed, dumped or stored.
"""

from __future__ import annotations

import argparse
import os
from urllib.parse import urlsplit, urlunsplit

from pydantic import BaseModel, ConfigDict, Field, SecretStr

from lera_flow.cache.keys import CacheScope
from lera_flow.cache.modes import CacheMode
from lera_flow.cache.store import DEFAULT_DIRECTORY


FLAGS: dict[str, str] = {
    "model": "--model",
    "api_base": "--api-base",
    "timeout_s": "--timeout",
    "retries": "--retries",
    "max_concurrency": "--max-concurrency",
    "budget_usd": "--budget",
    "max_calls": "--max-calls",
    "cache_mode": "--cache-mode (or LERA_FLOW_CACHE)",
    "cache_dir": "--cache-dir (or LERA_FLOW_CACHE_DIR)",
    "cache_scope": "--cache-scope",
}
"""The command-line flag behind each field, for error messages."""


class RouterSettings(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    model: str | None = Field(None, description="the run's default model (litellm string)")
    api_base: str | None = Field(None, description="base URL of an OpenAI-compatible server")
    api_key: SecretStr | None = Field(
        None, exclude=True, description="passed to litellm; default: the provider's env variable"
    )
    timeout_s: float = Field(60.0, gt=0.0, le=3600.0, description="seconds per attempt")
    retries: int = Field(3, ge=0, le=20, description="retries after the first attempt")
    backoff_initial_s: float = Field(0.5, ge=0.0, description="first backoff; doubles per retry")
    backoff_max_s: float = Field(20.0, ge=0.0, description="cap of one exponential backoff wait")
    max_retry_after_s: float = Field(
        120.0, ge=0.0, description="a Retry-After longer than this fails at once"
    )
    max_concurrency: int = Field(8, ge=1, le=1024, description="model calls in flight over the whole run")
    budget_usd: float | None = Field(None, ge=0.0, description="stop new calls past this known cost")
    max_calls: int | None = Field(None, ge=0, description="stop new provider calls past this many")
    cache_mode: CacheMode = Field(
        default_factory=lambda: os.environ.get("LERA_FLOW_CACHE", "record"), validate_default=True,
        description="live (no cache), record (read and write), replay (read only; a miss is an error), "
        "off; default: $LERA_FLOW_CACHE or record",
    )
    cache_dir: str = Field(
        default_factory=lambda: os.environ.get("LERA_FLOW_CACHE_DIR", DEFAULT_DIRECTORY), validate_default=True,
        description="folder of the response cache; default: $LERA_FLOW_CACHE_DIR or .lera_cache",
    )
    cache_scope: CacheScope = Field(
        "episode", description="episode (each call of each episode is its own sample) or prompt "
        "(equal prompts share one answer: runs are then not independent samples)",
    )
    scripted_replies: str | None = Field(
        None, description="YAML/JSON file of replies for the 'scripted' provider"
    )

    @classmethod
    def from_args(cls, args: argparse.Namespace, **overrides: object) -> "RouterSettings":
        """Settings from the CLI's model flags; a flag left out takes the field's default."""
        model = getattr(args, "model", None)
        if isinstance(model, list):  # `run --model A B`: the caller picks one per job
            model = model[0] if len(model) == 1 else None
        flags = {"api_base": "api_base", "timeout_s": "timeout", "retries": "retries",
                 "max_concurrency": "max_concurrency", "budget_usd": "budget", "max_calls": "max_calls",
                 "cache_mode": "cache_mode", "cache_dir": "cache_dir", "cache_scope": "cache_scope"}
        values: dict[str, object] = {"model": model}
        values.update({field: getattr(args, flag) for field, flag in flags.items()
                       if getattr(args, flag, None) is not None})
        values.update(overrides)
        from lera_flow.options import validate_flags

        return validate_flags(values, cls, FLAGS)


def redact_url(url: str | None) -> str | None:
    """``url`` without user info, query or fragment (safe to show or log)."""
    if not url:
        return url
    parts = urlsplit(url)
    host = parts.hostname or ""
    if parts.port:
        host = f"{host}:{parts.port}"
    return urlunsplit((parts.scheme, host, parts.path, "", ""))
