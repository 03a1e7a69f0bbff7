"""From a request body to a replan: form fields, base64 images, field errors, model rules.

Runs ``Replanner`` in-process with the offline ``reference`` model (no HTTP).
"""

from __future__ import annotations

import base64
import json

import pytest

from lera_flow.errors import ImageError, PlanError, UsageError
from lera_flow.router import Router, RouterSettings, ScriptedProvider
from lera_flow.service.catalog import Catalog
from lera_flow.service.replanning import Failure, Payload, Replanner, base64_images, request_from_form
from lera_flow.service.settings import ServiceSettings
from tests.servers import ROOT

PLAN = "locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'), done()"
FRAME = (ROOT / "docs" / "frames" / "tabletop_after_drop.png").read_bytes()
HINTS = {"plan": PLAN, "facts": ["the cyan block lies on the table"], "failure": "it was dropped"}


def replanner(router: Router | None = None, **settings: object) -> Replanner:
    config = ServiceSettings(trace_path=None, **settings)  # type: ignore[arg-type]
    catalog = Catalog(search_path=(), overrides=(), default_model=config.default_model)
    return Replanner(config, router or Router(RouterSettings(cache_mode="off")), catalog)


def test_form_fields_become_a_request() -> None:
    request, uploads = request_from_form(
        {"instruction": ["put it back"], "plan": [PLAN], "failed_action": ["4"], "objects": ["cyan block, red bowl"]},
        {"images": [FRAME], "hints": [b'{"plan": ["done()"]}']},
    )
    assert request.failed_action == 4 and request.objects == ["cyan block", "red bowl"]
    assert uploads == [FRAME] and request.hints is not None and request.hints.to_hints().plan == ("done()",)
    with pytest.raises(UsageError, match="form field 'plan' is given 2 times"):
        request_from_form({"instruction": ["x"], "plan": [PLAN, PLAN]}, {})
    with pytest.raises(UsageError, match="upload field 'image' is unknown; send camera frames as 'images'"):
        request_from_form({"instruction": ["x"], "plan": [PLAN]}, {"image": [FRAME]})


def test_field_errors_say_what_to_change() -> None:
    with pytest.raises(UsageError, match="request field 'instrucion' is unknown.*did you mean 'instruction'"):
        replanner().parse(Payload(json=b'{"instrucion": "x", "plan": "done()"}'))
    with pytest.raises(UsageError, match="request field 'api_key': .* never the API base or a key"):
        replanner().parse(Payload(json=b'{"instruction": "x", "plan": "done()", "api_key": "sk-1"}'))
    with pytest.raises(UsageError, match="request field instruction: field required"):
        replanner().parse(Payload(json=b'{"plan": "done()"}'))
    with pytest.raises(UsageError, match="not valid JSON"):
        replanner().parse(Payload(json=b"{plan"))


def test_base64_images_accept_data_urls_and_refuse_garbage() -> None:
    text = base64.b64encode(FRAME).decode()
    assert base64_images([text, "data:image/png;base64," + text]) == [FRAME, FRAME]
    with pytest.raises(ImageError, match=r"images\[1\] is not base64"):
        base64_images([text, "not base64 at all!"])


def test_too_many_images_and_models_a_request_may_not_choose() -> None:
    service = replanner(max_images=1, allow_models=("openai/gpt-4o*",))
    body = {"instruction": "x", "plan": PLAN}
    request, _ = request_from_form({k: [v] for k, v in body.items()}, {})
    with pytest.raises(ImageError, match="2 images in one request; this server takes at most 1"):
        service.images(request, [FRAME, FRAME])
    assert service.model(request.model_copy(update={"model": "openai/gpt-4o-mini"})) == "openai/gpt-4o-mini"
    with pytest.raises(UsageError, match="not served here"):
        service.model(request)  # the default 'reference' is not in the allowed list
    with pytest.raises(UsageError, match="reads a file on the server"):
        replanner().model(request.model_copy(update={"model": "scripted//etc/passwd"}))


def test_a_replan_with_reference_hints_and_an_index() -> None:
    body = {"instruction": "put the cyan block in the red bowl", "plan": PLAN, "failed_action": 4,
            "images": [base64.b64encode(FRAME).decode()], "hints": HINTS}
    trace: dict = {}
    answer = replanner().run(Payload(json=json.dumps(body).encode()), request_id="r1", trace=trace)
    assert not isinstance(answer, Failure)
    assert answer.plan == f"[{PLAN}]" and answer.model == "reference" and answer.request_id == "r1"
    assert trace["failed_action"] == "place('red bowl')" and trace["images"][0]["bytes"] == len(FRAME)
    assert answer.usage.calls == 3 and answer.cost == 0.0 and answer.cache_hit is False


def test_a_replan_without_a_valid_plan_is_a_plan_error_with_its_stages() -> None:
    router = Router(RouterSettings(cache_mode="off"),
                    providers={"scripted": ScriptedProvider(["I would rather not say."], cycle=True)})
    body = {"instruction": "x", "plan": PLAN, "failed_action": 4, "pipeline": "ra", "model": "scripted"}
    answer = replanner(router, allow_models=("scripted",)).run(Payload(json=json.dumps(body).encode()),
                                                              request_id="r2", trace={})
    assert isinstance(answer, Failure) and isinstance(answer.error, PlanError)
    assert [s.stage for s in answer.stages] == ["replan"] and answer.stages[0].attempts >= 2  # re-asked
    with pytest.raises(UsageError, match="the hints' plan given is not a plan"):
        bad_hints = {**body, "model": "reference", "hints": {"plan": ["fly('moon')"]}}
        replanner().run(Payload(json=json.dumps(bad_hints).encode()), request_id="r3", trace={})


def test_each_pipeline_and_model_is_loaded_once_per_server(monkeypatch: pytest.MonkeyPatch) -> None:
    """The hot path loads nothing: YAML, templates and the action schema are read at the first
    request naming a (pipeline, model) pair and reused by every later one."""
    import lera_flow.pipeline.loader as loader

    loads: list[tuple[str, str | None]] = []
    real = loader.load_pipeline

    def counting(name, **kwargs):  # type: ignore[no-untyped-def]
        loads.append((str(name), kwargs.get("default_model")))
        return real(name, **kwargs)

    monkeypatch.setattr(loader, "load_pipeline", counting)
    service = replanner()
    body = {"instruction": "put the cyan block in the red bowl", "plan": PLAN, "failed_action": 4,
            "images": [base64.b64encode(FRAME).decode()], "hints": HINTS}
    answers = [service.run(Payload(json=json.dumps(body).encode()), request_id=f"r{i}", trace={}) for i in range(3)]
    assert all(not isinstance(a, Failure) and a.plan == f"[{PLAN}]" for a in answers)
    again = service.run(Payload(json=json.dumps({**body, "pipeline": "ra"}).encode()), request_id="r9", trace={})
    assert not isinstance(again, Failure)
    assert loads == [("lera", "reference"), ("ra", "reference")]
    assert service.catalog.pipeline("lera", "reference") is service.catalog.pipeline("lera", "reference")


def test_a_request_may_choose_only_the_servers_models_by_default() -> None:
    request, _ = request_from_form({"instruction": ["x"], "plan": [PLAN]}, {})
    service = replanner(default_model="openai/gpt-4o")
    assert service.model(request) == "openai/gpt-4o"
    with pytest.raises(UsageError, match="'ollama/llava' is not served here \\(allowed: openai/gpt-4o\\)"):
        service.model(request.model_copy(update={"model": "ollama/llava"}))
    assert replanner(allow_models=("*",)).model(request.model_copy(update={"model": "ollama/llava"})) == "ollama/llava"


def test_the_loaded_pipelines_are_bounded(monkeypatch: pytest.MonkeyPatch) -> None:
    from lera_flow.service import catalog as catalog_module

    monkeypatch.setattr(catalog_module, "MAX_LOADED", 2)
    catalog = Catalog(search_path=(), overrides=(), default_model="reference")
    first = catalog.pipeline("ra", "openai/a")
    catalog.pipeline("ra", "openai/b")
    assert catalog.pipeline("ra", "openai/a") is first  # still loaded: used last
    catalog.pipeline("ra", "openai/c")  # evicts openai/b, the least recently used
    assert list(catalog._loaded) == [("ra", "openai/a"), ("ra", "openai/c")]
