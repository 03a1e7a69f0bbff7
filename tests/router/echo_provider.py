"""A third-party provider as a package would ship it: a factory under ``lera_flow.providers``."""

from __future__ import annotations

from lera_flow.router.request import CompletionRequest, ProviderReply

PLAN = "locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'), done()"


class EchoProvider:
    """Answers every stage with a fixed plan and says which model string it was asked for."""

    cacheable = False
    local = True

    def __init__(self, settings: object) -> None:
        self.settings = settings
        self.models: list[str] = []

    def complete(self, request: CompletionRequest, *, provider: str) -> ProviderReply:
        self.models.append(request.model)
        return ProviderReply(text=PLAN, model_id=f"{provider}:{request.model}")


def make(settings: object) -> EchoProvider:
    return EchoProvider(settings)
