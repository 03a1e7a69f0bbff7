"""Provider-agnostic model calls: the router, its settings and built-in providers.

``Router(settings, cache).complete(CompletionRequest) -> Completion``;
``build_router`` (the one factory) makes one from settings (or CLI arguments);
``model_ref`` reads a model string. litellm is only imported when a real
provider is called.
"""

from lera_flow.router import registry
from lera_flow.router.accounting import Accounting, AccountingTotals, ModelTotals
from lera_flow.router.build import build_router
from lera_flow.router.model_ref import ModelRef, model_ref
from lera_flow.router.provider_limits import ConcurrencyLimits
from lera_flow.router.reference import REFERENCE_LABEL, ReferenceProvider, is_reference
from lera_flow.router.request import Completion, CompletionRequest, ProviderReply
from lera_flow.router.router import Router, provider_of
from lera_flow.router.scripted import ScriptedProvider
from lera_flow.router.settings import RouterSettings

__all__ = [
    "Accounting",
    "AccountingTotals",
    "Completion",
    "CompletionRequest",
    "ConcurrencyLimits",
    "ModelRef",
    "ModelTotals",
    "ProviderReply",
    "REFERENCE_LABEL",
    "ReferenceProvider",
    "Router",
    "RouterSettings",
    "ScriptedProvider",
    "build_router",
    "is_reference",
    "model_ref",
    "provider_of",
    "registry",
]
