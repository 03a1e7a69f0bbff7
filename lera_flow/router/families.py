"""The provider families lera-flow knows on the wire: how each one's ``--api-base`` reads.

One ``ProviderFamily`` per litellm prefix says which path litellm appends to an
``api_base`` (so a URL given with or without the version path is normalised),
which variable holds the provider's key and which hosts that key may go to.
Not for calling anything: ``litellm_provider`` does that with these facts.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from urllib.parse import urlsplit, urlunsplit


@dataclass(frozen=True)
class ProviderFamily:
    """What one litellm prefix expects of an ``api_base`` and where its key belongs."""

    name: str
    """The family's name in the table (``openai``, ``openai-compatible``, ...)."""
    prefixes: tuple[str, ...]
    """litellm model-string prefixes served by this family."""
    example: str
    base_path: str
    """The path an ``api_base`` ends with for litellm (``/v1``, ``/v1beta`` or none)."""
    endpoint: str
    """What litellm appends to the base (``{model}`` is the model name)."""
    strip: tuple[str, ...] = ()
    """Path endings a user may add that litellm adds itself (removed)."""
    forms: tuple[str, ...] = ()
    """``--api-base`` spellings that reach the same endpoint (``HOST`` stands for the server)."""
    key_env: str | None = None
    """The provider's own key variable (litellm reads it by default)."""
    hosts: tuple[str, ...] = ()
    """Hosts (``.suffix`` matches subdomains) that the provider's own key may go to."""
    base_env: str | None = None
    """A variable naming the user's own endpoint (Azure's resource): its host is own too."""
    base_variables: tuple[str, ...] = ()
    """The variables litellm reads a base URL from when no ``--api-base`` is given, each named
    after the prefix it serves (``HOSTED_VLLM_API_BASE`` for ``hosted_vllm``)."""
    default_base: str = ""
    asks_its_server: bool = False
    """litellm asks the model server itself for the model's facts (vision, price): unknown
    before a run, so lera-flow does not ask."""
    vision: str = "litellm's list"
    cost: str = "litellm's cost map"
    query: str = ""
    """Query litellm adds (shown in the URL a 404 names)."""

    def base_variables_for(self, prefix: str) -> tuple[str, ...]:
        """The base-URL variables of model strings ``prefix/...``, in the order litellm reads them."""
        return tuple(v for v in self.base_variables if v.startswith(prefix.upper() + "_"))

    def owns(self, url: str | None) -> bool:
        """Whether ``url`` (None: the provider's default) is this provider's own host."""
        if url is None:
            return True
        host = (urlsplit(url).hostname or "").lower()
        return any(host == h or (h.startswith(".") and host.endswith(h)) for h in self.hosts)

    def normalise(self, url: str) -> str:
        """``url`` as litellm wants it for this family: endpoint and version path fixed."""
        parts = urlsplit(url)
        path = parts.path.rstrip("/")
        for ending in self.strip:
            if path.endswith(ending):
                path = path[: -len(ending)].rstrip("/")
                break
        if self.base_path and not _VERSION.search(path):
            path += self.base_path
        return urlunsplit((parts.scheme, parts.netloc, path, parts.query, ""))

    def url_for(self, api_base: str | None, model: str) -> str:
        """The URL litellm builds for ``model`` at ``api_base`` (for error messages)."""
        base = self.normalise(api_base) if api_base else self.default_base
        from lera_flow.router.model_ref import model_ref

        name = model_ref(model).name
        return f"{base.rstrip('/')}{self.endpoint.format(model=name)}{self.query}"


_VERSION = re.compile(r"/v\d+(beta\d*|alpha\d*)?$")

FAMILIES: tuple[ProviderFamily, ...] = (
    ProviderFamily(
        forms=("HOST", "HOST/v1", "HOST/v1/chat/completions"),
        name="openai", prefixes=("openai",), example="openai/gpt-4o", base_path="/v1",
        endpoint="/chat/completions", strip=("/chat/completions",), key_env="OPENAI_API_KEY",
        hosts=("api.openai.com",), default_base="https://api.openai.com/v1",
        base_variables=("OPENAI_API_BASE", "OPENAI_BASE_URL"),
    ),
    ProviderFamily(
        forms=("HOST", "HOST/v1", "HOST/v1/chat/completions"),
        name="openai-compatible (vLLM, LM Studio, llama.cpp)", prefixes=("hosted_vllm", "lm_studio"),
        example="openai/<name> or hosted_vllm/<name> with --api-base", base_path="/v1",
        endpoint="/chat/completions", strip=("/chat/completions",),
        vision="set vision: true", cost="unknown: --price",
        base_variables=("HOSTED_VLLM_API_BASE", "LM_STUDIO_API_BASE"),
    ),
    ProviderFamily(
        forms=("HOST", "HOST/v1", "HOST/v1/messages"),
        name="anthropic", prefixes=("anthropic",), example="anthropic/claude-sonnet-4-5", base_path="",
        endpoint="/v1/messages", strip=("/v1/messages", "/v1"), key_env="ANTHROPIC_API_KEY",
        hosts=("api.anthropic.com",), default_base="https://api.anthropic.com",
        base_variables=("ANTHROPIC_API_BASE", "ANTHROPIC_BASE_URL"),
    ),
    ProviderFamily(
        forms=("HOST", "HOST/v1beta", "HOST/v1beta/models"),
        name="gemini", prefixes=("gemini",), example="gemini/gemini-2.5-flash", base_path="/v1beta",
        endpoint="/models/{model}:generateContent", strip=("/models",), key_env="GEMINI_API_KEY",
        hosts=("generativelanguage.googleapis.com",),
        default_base="https://generativelanguage.googleapis.com/v1beta",
        base_variables=("GEMINI_API_BASE",),
    ),
    ProviderFamily(
        forms=("HOST", "HOST/v1", "HOST/api", "HOST/api/generate", "HOST/api/chat"),
        name="ollama", prefixes=("ollama", "ollama_chat"), example="ollama/llava (ollama_chat/llava: /api/chat)",
        base_path="", endpoint="/api/generate", strip=("/api/generate", "/api/chat", "/api", "/v1"),
        default_base="http://localhost:11434", vision="set vision: true for llava-style models", asks_its_server=True,
        cost="unknown: --price", base_variables=("OLLAMA_API_BASE",),
    ),
    ProviderFamily(
        forms=("HOST", "HOST/openai", "HOST/openai/deployments/DEPLOYMENT/chat/completions"),
        name="azure", prefixes=("azure",), example="azure/<deployment> --api-base https://NAME.openai.azure.com",
        base_path="", endpoint="/openai/deployments/{model}/chat/completions",
        strip=("/openai",), key_env="AZURE_API_KEY", base_env="AZURE_API_BASE",
        hosts=(".openai.azure.com", ".cognitiveservices.azure.com", ".services.ai.azure.com"),
        vision="set vision: true (deployments are not in litellm's list)", cost="unknown: --price",
        query="?api-version=...", base_variables=("AZURE_API_BASE",),
    ),
    ProviderFamily(
        forms=("HOST", "HOST/v1", "HOST/v1/chat/completions"),
        name="mistral", prefixes=("mistral",), example="mistral/pixtral-12b-2409", base_path="/v1",
        endpoint="/chat/completions", strip=("/chat/completions",), key_env="MISTRAL_API_KEY",
        hosts=("api.mistral.ai",), default_base="https://api.mistral.ai/v1",
    ),
    ProviderFamily(
        forms=("HOST/api", "HOST/api/v1", "HOST/api/v1/chat/completions"),
        name="openrouter", prefixes=("openrouter",), example="openrouter/<vendor>/<model>", base_path="/v1",
        endpoint="/chat/completions", strip=("/chat/completions",), key_env="OPENROUTER_API_KEY",
        hosts=("openrouter.ai",), default_base="https://openrouter.ai/api/v1",
    ),
)
"""Every family the provider table lists, in the order it lists them."""

_BY_PREFIX = {prefix: family for family in FAMILIES for prefix in family.prefixes}


def family_of(provider: str) -> ProviderFamily | None:
    """The family serving the litellm prefix ``provider``; None for one the table lacks."""
    return _BY_PREFIX.get(provider)


def asks_its_server(provider: str) -> bool:
    """Whether litellm would ask ``provider``'s server for model facts (Ollama)."""
    family = family_of(provider)
    return family is not None and family.asks_its_server


def needs_no_key(provider: str) -> bool:
    """Whether ``provider``'s family has no key of its own (local and OpenAI-compatible servers)."""
    family = family_of(provider)
    return family is not None and family.key_env is None


def base_variables(provider: str) -> tuple[str, ...]:
    """The variables litellm reads ``provider``'s base URL from (none for a family the table lacks)."""
    family = family_of(provider)
    return family.base_variables_for(provider) if family is not None else ()


def normalise_api_base(provider: str, url: str | None) -> str | None:
    """``url`` fixed for ``provider``'s family (unknown families: unchanged)."""
    family = family_of(provider)
    if url is None or family is None:
        return url
    # Azure's own endpoints are normalised to the bare host; 'azure/...' plus '/openai/...'
    # paths beyond it are litellm's to build.
    if family.name == "azure":
        parts = urlsplit(url)
        path = parts.path.rstrip("/")
        index = path.find("/openai")
        path = path[:index] if index >= 0 else path
        return urlunsplit((parts.scheme, parts.netloc, path, parts.query, ""))
    return family.normalise(url)
