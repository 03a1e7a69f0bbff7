"""Checks before the first episode or request: model strings, ``--api-base``, credentials, prices, search path.

``check_run(models, settings, search_path)`` raises a one-line ``UsageError``
(or ``AuthenticationError`` for missing credentials) before anything is
spent. Credentials are checked the way litellm itself reports them
(``litellm.validate_environment``); litellm is imported only when a remote
provider is in use.
"""

from __future__ import annotations

import os
from typing import Iterable
from urllib.parse import urlsplit

from lera_flow.errors import AuthenticationError, UsageError
from lera_flow.router.families import asks_its_server, needs_no_key
from lera_flow.router.model_ref import model_ref
from lera_flow.router.keys import api_key_for, own_host
from lera_flow.router.settings import RouterSettings, azure_api_version, redact_url



def check_model_string(model: str) -> None:
    """A model string litellm can route (``provider/name``), or one of ours."""
    if not model or model != model.strip() or any(c.isspace() for c in model):
        raise UsageError(f"--model {model!r}: a model string has no spaces, e.g. openai/gpt-4o")
    ref = model_ref(model)
    if not ref.served_by_litellm:
        return
    if "/" in model and not (ref.provider and ref.name):
        raise UsageError(f"--model {model!r}: expected provider/name, e.g. openai/gpt-4o")
    if ref.provider == "openai" and ref.name:
        return  # the common case (and every OpenAI-compatible server): no need to import litellm
    from lera_flow.router.litellm_provider import import_litellm

    litellm = import_litellm()
    try:
        litellm.get_llm_provider(model)
    except Exception:  # noqa: BLE001 - litellm raises BadRequestError for an unknown provider
        raise UsageError(
            f"--model {model!r}: litellm knows no provider {ref.provider!r}; use a litellm model string "
            "such as openai/gpt-4o, gemini/gemini-1.5-pro, ollama/llava, or openai/<name> with --api-base"
        ) from None


def check_api_base(url: str | None) -> None:
    if url is None:
        return
    parts = urlsplit(url)
    if parts.scheme not in ("http", "https") or not parts.hostname:
        raise UsageError(f"--api-base {redact_url(url)!r} is not an http(s) URL, e.g. http://localhost:8000/v1 "
                         "(`lera-flow providers` lists each provider's forms)")


def check_credentials(model: str, settings: RouterSettings) -> None:
    """Raise ``AuthenticationError`` when litellm reports the provider's key missing."""
    ref = model_ref(model)
    provider = ref.provider
    if not ref.served_by_litellm or settings.api_key is not None:
        return
    if settings.api_key_env:
        api_key_for(provider, settings, model)  # raises when the named variable is unset
        return
    if settings.api_base and not own_host(provider, settings.api_base):
        return  # another host: the provider's key is not sent (a placeholder is)
    if settings.api_base and needs_no_key(provider):
        return  # local servers: no key needed
    if provider == "openai" and os.environ.get("OPENAI_API_KEY"):
        return  # the key litellm would find (no need to import it to know)
    if provider == "azure":
        _check_azure(model, settings)
        return
    from lera_flow.router.litellm_provider import import_litellm

    report = import_litellm().validate_environment(model=model)
    missing = [k for k in report.get("missing_keys", []) if not k.endswith("_API_BASE") or not settings.api_base]
    if not report.get("keys_in_environment", True) and missing:
        error = AuthenticationError(
            f"missing {', '.join(missing)}: set it in the environment (it is never written to caches, "
            "logs or reports)", provider=provider, model=model, retryable=False,
        )
        error.exit_code = 2  # found before anything ran: a usage problem, not a run with failures
        raise error


def _check_azure(model: str, settings: RouterSettings) -> None:
    """Azure needs an endpoint, a key and an API version; each may come from a flag or a variable."""
    missing = [name for name, given in (
        ("--api-base or AZURE_API_BASE", settings.api_base or os.environ.get("AZURE_API_BASE")),
        ("AZURE_API_KEY (or --api-key-env)", os.environ.get("AZURE_API_KEY") or os.environ.get("AZURE_AD_TOKEN")),
        ("--api-version or AZURE_API_VERSION", azure_api_version(settings)),
    ) if not given]
    if missing:
        error = AuthenticationError(f"Azure OpenAI needs {', '.join(missing)}", provider="azure", model=model,
                                    retryable=False)
        error.exit_code = 2
        raise error


def check_search_path(search_path: Iterable[str]) -> None:
    for entry in [*search_path, *(p for p in os.environ.get("LERA_FLOW_PATH", "").split(os.pathsep) if p)]:
        if not os.path.isdir(entry):
            what = "is not a folder" if os.path.exists(entry) else "does not exist"
            raise UsageError(f"search path entry {entry!r} {what} (--search-path / LERA_FLOW_PATH)")


def price_known(model: str, settings: RouterSettings) -> bool:
    """Whether a call's cost can be told: ``--price`` names the model, it runs in-process,
    or litellm's cost map prices it (Ollama's facts would come from its server: unknown)."""
    provider = model_ref(model).provider
    if model in settings.prices or model_ref(model).in_process:
        return True
    if asks_its_server(provider):
        return False
    from lera_flow.router.litellm_provider import import_litellm

    try:
        info = import_litellm().get_model_info(model)
    except Exception:  # noqa: BLE001 - litellm raises for a model missing from its map
        return False
    return info.get("input_cost_per_token") is not None and info.get("output_cost_per_token") is not None


def check_prices(models: Iterable[str], settings: RouterSettings) -> list[str]:
    """The models whose price is unknown; a ``--budget`` they would escape is refused unless
    ``--max-calls`` bounds the run."""
    unknown = [m for m in sorted(set(models)) if not price_known(m, settings)]
    if unknown and settings.budget_usd is not None and settings.max_calls is None:
        first = unknown[0]
        raise UsageError(f"--budget {settings.budget_usd:g} cannot stop a run whose cost is unknown for "
                         f"{', '.join(unknown)}: give --price {first}=IN,OUT (USD per million input, output "
                         "tokens) or bound the calls with --max-calls N")
    return unknown


def check_run(models: Iterable[str], settings: RouterSettings, search_path: Iterable[str] = ()) -> list[str]:
    """Every check, in the order a user fixes them; the models whose price is unknown
    (for the caller to name)."""
    check_search_path(search_path)
    check_api_base(settings.api_base)
    distinct = sorted(set(models))
    for model in distinct:
        check_model_string(model)
    for model in distinct:
        check_credentials(model, settings)
    return check_prices(distinct, settings)
