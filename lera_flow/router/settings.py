"""Router settings: the knobs of every model call, as one pydantic value.

``RouterSettings`` holds the ``api_base`` (and the key variable, Azure's API version), timeout,
retries and backoff, the per-provider concurrency limit, the budget and the
cache choice. ``from_args`` reads them from the CLI's common model options.
The API key is a ``SecretStr``: never printed, dumped or stored.
"""

from __future__ import annotations

import argparse
import os
from urllib.parse import urlsplit, urlunsplit

from typing import Any

from pydantic import BaseModel, ConfigDict, Field, SecretStr, model_validator

from lera_flow import defaults
from lera_flow.cache.keys import CacheScope
from lera_flow.cache.modes import CacheMode


FLAGS: dict[str, str] = {
    "api_base": "--api-base",
    "api_key_env": "--api-key-env",
    "api_version": "--api-version (or AZURE_API_VERSION)",
    "timeout_s": "--timeout",
    "retries": "--retries",
    "max_concurrency": "--max-concurrency",
    "budget_usd": "--budget",
    "max_calls": "--max-calls",
    "vision": "--vision",
    "prices": "--price",
    "cache_mode": "--cache-mode (or LERA_FLOW_CACHE)",
    "cache_dir": "--cache-dir (or LERA_FLOW_CACHE_DIR)",
    "cache_scope": "--cache-scope",
}
"""The command-line flag behind each field, for error messages."""


class RouterSettings(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    api_base: str | None = Field(None, description="base URL of the provider's server, with or without "
                                  "its version path (normalised per provider: `lera-flow providers`)")
    api_key_env: str | None = Field(
        None, pattern=r"^[A-Za-z_][A-Za-z0-9_]*$",
        description="variable holding the key for --api-base (a provider's own key goes only to its own host)",
    )
    api_version: str | None = Field(
        None, min_length=1, description="Azure OpenAI API version, e.g. 2024-06-01; default: $AZURE_API_VERSION"
    )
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
    max_concurrency: int = Field(defaults.MAX_CONCURRENCY, ge=1, le=1024, description="model calls in flight over the whole run")
    budget_usd: float | None = Field(None, ge=0.0, description="stop new calls past this known cost")
    max_calls: int | None = Field(None, ge=0, description="stop new provider calls past this many")
    cache_mode: CacheMode = Field(
        default_factory=defaults.cache_mode, validate_default=True,
        description="live (no cache), record (read and write), replay (read only; a miss is an error), "
        "off; default: $LERA_FLOW_CACHE or record",
    )
    cache_dir: str = Field(
        default_factory=defaults.cache_dir, validate_default=True,
        description="folder of the response cache; default: $LERA_FLOW_CACHE_DIR or .lera_cache",
    )
    cache_scope: CacheScope = Field(
        "episode", description="episode (each call of each episode is its own sample) or prompt "
        "(equal prompts share one answer: runs are then not independent samples)",
    )
    vision: dict[str, bool] = Field(
        default_factory=dict,
        description="model string -> whether it sees images, over litellm's list and the pipeline file",
    )
    prices: dict[str, tuple[float, float]] = Field(
        default_factory=dict,
        description="model string -> (input, output) USD per million tokens, over litellm's cost map",
    )
    scripted_replies: str | None = Field(
        None, description="YAML/JSON file of replies for the 'scripted' provider"
    )

    @model_validator(mode="before")
    @classmethod
    def _no_model(cls, data: Any) -> Any:
        """The model is the request's, never the router's: a ``model`` that older
        ``run.json`` files and callers carry is dropped."""
        if isinstance(data, dict) and "model" in data:
            data = {k: v for k, v in data.items() if k != "model"}
        return data

    @classmethod
    def from_args(cls, args: argparse.Namespace, **overrides: object) -> "RouterSettings":
        """Settings from the CLI's model flags; a flag left out takes the field's default."""
        overrides.pop("model", None)
        flags = {"api_base": "api_base", "api_key_env": "api_key_env", "api_version": "api_version",
                 "timeout_s": "timeout", "retries": "retries",
                 "max_concurrency": "max_concurrency", "budget_usd": "budget", "max_calls": "max_calls",
                 "cache_mode": "cache_mode", "cache_dir": "cache_dir", "cache_scope": "cache_scope"}
        values: dict[str, object] = {}
        values.update({field: getattr(args, flag) for field, flag in flags.items()
                       if getattr(args, flag, None) is not None})
        if getattr(args, "vision", None):
            values["vision"] = parse_vision(args.vision)
        if getattr(args, "price", None):
            values["prices"] = parse_prices(args.price)
        values.update(overrides)
        from lera_flow.option_assignments import validate_flags

        return validate_flags(values, cls, FLAGS)


def parse_vision(items: list[str]) -> dict[str, bool]:
    """``--vision MODEL=true|false`` flags as a mapping (a bad one is a one-line usage error)."""
    from lera_flow.errors import UsageError

    out: dict[str, bool] = {}
    for item in items:
        model, sep, value = item.rpartition("=")
        if not sep or not model or value.lower() not in ("true", "false"):
            raise UsageError(f"--vision {item!r}: expected MODEL=true or MODEL=false, e.g. ollama/llava=true")
        out[model] = value.lower() == "true"
    return out


def parse_prices(items: list[str]) -> dict[str, tuple[float, float]]:
    """``--price MODEL=IN,OUT`` flags (USD per million input and output tokens)."""
    from lera_flow.errors import UsageError

    out: dict[str, tuple[float, float]] = {}
    for item in items:
        model, sep, value = item.rpartition("=")
        parts = value.split(",")
        try:
            prices = tuple(float(p) for p in parts)
        except ValueError:
            prices = ()
        if not sep or not model or len(prices) != 2 or min(prices) < 0:
            raise UsageError(f"--price {item!r}: expected MODEL=IN,OUT in USD per million input and output "
                             "tokens, e.g. azure/my-gpt4o=2.5,10")
        out[model] = (prices[0], prices[1])
    return out


def price_of(settings: RouterSettings, model: str, prompt_tokens: int | None,
             completion_tokens: int | None) -> float | None:
    """A call's cost from ``settings.prices`` (None: no price given, or tokens unknown)."""
    price = settings.prices.get(model)
    if price is None or prompt_tokens is None or completion_tokens is None:
        return None
    return (prompt_tokens * price[0] + completion_tokens * price[1]) / 1_000_000


def azure_api_version(settings: RouterSettings) -> str | None:
    """The Azure API version a call uses: the setting, else $AZURE_API_VERSION."""
    return settings.api_version or os.environ.get("AZURE_API_VERSION") or None


def redact_url(url: str | None) -> str | None:
    """``url`` without user info, query or fragment (safe to show or log)."""
    if not url:
        return url
    parts = urlsplit(url)
    host = parts.hostname or ""
    if parts.port:
        host = f"{host}:{parts.port}"
    return urlunsplit((parts.scheme, host, parts.path, "", ""))
