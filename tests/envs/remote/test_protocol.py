"""The protocol's documentation and its server agree with the models."""

from __future__ import annotations

from lera_flow.envs.remote.protocol import ENDPOINTS, EnvInfo, schema_markdown
from lera_flow.envs.remote.server import create_env_app
from tests.agent.fake_env import FakeEnv
from tests.servers import ROOT

DOC = ROOT / "docs" / "remote-env.md"


def test_the_doc_shows_the_generated_endpoints_and_schemas() -> None:
    text = DOC.read_text(encoding="utf-8")
    block = text.split("<!-- protocol:begin -->\n", 1)[1].split("<!-- protocol:end -->", 1)[0]
    assert block == schema_markdown()  # regenerate: python -m lera_flow.envs.remote.protocol
    assert "not tested here" in text.lower() and "AI2-THOR cannot be installed offline" in text


def test_the_server_has_exactly_the_documented_routes() -> None:
    app = create_env_app(FakeEnv, EnvInfo(name="fake", action_schema="tabletop"))
    served = {(method, route.path) for route in app.routes if route.path.startswith("/v1/")  # type: ignore[attr-defined]
              for method in route.methods}  # type: ignore[attr-defined]
    assert served == {(e.method, e.path) for e in ENDPOINTS}
