"""A model string read once: which provider serves it and what else the string says.

``model_ref("openai/gpt-4o")`` is the one function that splits a model string
(litellm's naming: ``provider/name``; ``reference`` and ``scripted/<file>`` are ours);
code outside the router asks the ``ModelRef`` it returns, never the string. Not
for calling anything: the router picks the provider object from ``provider``.
"""

from __future__ import annotations

from functools import lru_cache

from pydantic import BaseModel, ConfigDict

REFERENCE = "reference"
"""The built-in offline replanner's provider name (privileged, not a VLM)."""
REFERENCE_LABEL = "reference (privileged, not a VLM)"
"""How reports and the CLI name it."""
SCRIPTED = "scripted"
"""The built-in provider of fixed replies (``scripted/<file.yaml>``), for tests."""
IN_PROCESS_PROVIDERS = frozenset({REFERENCE, SCRIPTED})
"""The built-in providers answered in this process: no network, key, price or retries."""


class ModelRef(BaseModel):
    """What a model string names: ``text`` as given, its ``provider`` and the ``name`` after it."""

    model_config = ConfigDict(frozen=True)

    text: str
    provider: str
    """The part before the first ``/`` (the whole string when it has none): ``openai``."""
    name: str
    """The part after it (``gpt-4o``; an Azure deployment; a scripted file); '' when none."""

    @property
    def in_process(self) -> bool:
        """Answered in this process (``reference``, ``scripted``): no network, key or price."""
        return self.provider in IN_PROCESS_PROVIDERS

    @property
    def is_reference(self) -> bool:
        return self.provider == REFERENCE

    @property
    def reads_a_file(self) -> bool:
        """``scripted/<file>``: the replies come from a file on this machine."""
        return self.provider == SCRIPTED and bool(self.name)

    @property
    def registered(self) -> bool:
        """Served by a provider registered by name (built-in or a ``lera_flow.providers`` entry point)."""
        from lera_flow.router.registry import is_registered

        return is_registered(self.provider)

    @property
    def served_by_litellm(self) -> bool:
        """Neither in-process nor registered: litellm makes the call (and must be imported)."""
        return not self.in_process and not self.registered

    @property
    def label(self) -> str:
        """How reports, tables and the CLI name the model."""
        return REFERENCE_LABEL if self.is_reference else self.text


@lru_cache(maxsize=1024)
def model_ref(text: str) -> ModelRef:
    """``text`` read as a model string (``openai/gpt-4o`` -> provider ``openai``, name ``gpt-4o``)."""
    provider, _, name = text.partition("/")
    return ModelRef(text=text, provider=provider, name=name)
