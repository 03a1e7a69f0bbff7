"""A call's address: where it went is part of its identity; credentials never are."""

from __future__ import annotations

from lera_flow.router.address import call_address, normalized_base
from lera_flow.router.router import Router
from lera_flow.router.settings import RouterSettings
from tests.router.builders import request


def test_the_api_base_is_normalised_without_credentials() -> None:
    assert normalized_base("HTTP://User:secret@LocalHost:8000/v1/?key=abc#x") == "http://localhost:8000/v1"
    assert normalized_base("http://localhost:8000/v1/") == normalized_base("http://localhost:8000/v1")
    assert normalized_base("http://localhost:8000/v1") != normalized_base("http://localhost:8001/v1")


def test_the_address_comes_from_the_flag_then_the_environment_then_the_default() -> None:
    flag = RouterSettings(api_base="http://127.0.0.1:8000/v1")
    env = {"OPENAI_API_BASE": "http://10.0.0.1:9000/v1"}
    assert call_address("openai", "openai/x", flag, env) == {"api_base": "http://127.0.0.1:8000/v1"}
    assert call_address("openai", "openai/x", RouterSettings(), env) == {"api_base": "http://10.0.0.1:9000/v1"}
    assert call_address("openai", "openai/x", RouterSettings(), {}) == {"api_base": "default"}


def test_azure_names_the_deployment_and_the_api_version() -> None:
    env = {"AZURE_API_BASE": "https://lab.openai.azure.com", "AZURE_API_VERSION": "2024-06-01"}
    one = call_address("azure", "azure/gpt4o-east", RouterSettings(), env)
    assert one == {"api_base": "https://lab.openai.azure.com", "deployment": "gpt4o-east",
                   "api_version": "2024-06-01"}
    assert call_address("azure", "azure/gpt4o-east", RouterSettings(), {**env, "AZURE_API_VERSION": "2025-01-01"}) != one
    flag = call_address("azure", "azure/gpt4o-east", RouterSettings(api_version="2025-01-01"), env)
    assert flag["api_version"] == "2025-01-01"  # --api-version wins over the variable, as in the call


def test_the_forms_of_one_api_base_are_one_address() -> None:
    forms = ["http://lab:8000", "http://lab:8000/v1", "http://lab:8000/v1/chat/completions"]
    assert len({call_address("openai", "openai/llava", RouterSettings(api_base=url), {})["api_base"]
                for url in forms}) == 1


def test_another_server_or_deployment_is_another_identity() -> None:
    def key(settings: RouterSettings, model: str = "openai/x") -> str:
        router = Router(settings)
        name, provider = router.provider_for(model)
        return router.identity(name, provider, request(model), None).key()

    here = key(RouterSettings(api_base="http://127.0.0.1:8000/v1"))
    assert here == key(RouterSettings(api_base="http://127.0.0.1:8000/v1/"))
    assert here != key(RouterSettings(api_base="http://127.0.0.1:1/v1"))
    assert key(RouterSettings(), "azure/east") != key(RouterSettings(), "azure/west")


def test_the_key_never_holds_a_secret() -> None:
    router = Router(RouterSettings(api_base="http://user:hunter2@127.0.0.1:8000/v1?token=hunter2",
                                   api_key="sk-secret-123"))
    name, provider = router.provider_for("openai/x")
    dumped = router.identity(name, provider, request("openai/x"), None).model_dump_json()
    assert "hunter2" not in dumped and "sk-secret" not in dumped
