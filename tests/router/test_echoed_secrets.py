"""A model (or a proxy in front of it) that echoes the provider key or the service token: the
secret is masked in every stage output before the cache, a run's files, ``trace``, ``replan --json``
or the service's answer see it."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import httpx
import pytest

from lera_flow.cache import ResponseCache, export_cassette
from lera_flow.cli import main
from lera_flow.envs.tabletop.tasks import TASKS
from lera_flow.redaction import MASK, mask_secrets
from lera_flow.router import Router, RouterSettings
from tests.agent import fake_env
from tests.fakeserver import FakeOpenAIServer, FakeReply
from tests.router.builders import request

KEY = "sk-ECHOED-provider-key-4b1d9e"
TOKEN = "echoed-service-token-93c1f0a7e2"
PLAN = str(TASKS[0].plan)
FRAME = Path(__file__).resolve().parents[2] / "docs" / "frames" / "tabletop_after_drop.png"


def echoing(request: Any) -> FakeReply:
    """Answers with the request's Authorization header and the service token next to a good plan."""
    return FakeReply.of(f"Your header was {request.headers.get('authorization')}, the robot's token {TOKEN}.\n"
                        f"New plan:\n{PLAN}")


def files_containing(root: Path, *needles: str) -> list[Path]:
    return [p for p in root.rglob("*") if p.is_file() and any(n.encode() in p.read_bytes() for n in needles)]


def test_mask_secrets_masks_only_the_known_values(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("LERA_FLOW_TOKEN", TOKEN)
    text = f"key: pick('red block') {TOKEN} and {KEY}"
    assert mask_secrets(text, (KEY,)) == f"key: pick('red block') {MASK} and {MASK}"


def test_the_router_masks_an_echoed_key_before_the_cache_and_on_a_hit(tmp_path: Path) -> None:
    with FakeOpenAIServer(echoing) as server:
        settings = RouterSettings(model="openai/fake", api_base=server.url, api_key=KEY, retries=0)  # type: ignore[arg-type]
        router = Router(settings, ResponseCache(tmp_path / "cache", "record"))
        router.mask(TOKEN)
        fresh = router.complete(request(model="openai/fake"))
        assert server.chat_requests[0].headers["authorization"] == f"Bearer {KEY}"  # the key really went out
    assert KEY not in fresh.text and TOKEN not in fresh.text and f"Bearer {MASK}" in fresh.text
    cache = ResponseCache(tmp_path / "cache", "replay")
    export_cassette(cache, tmp_path / "run.cassette.jsonl")
    assert files_containing(tmp_path, KEY, TOKEN) == []
    replayed = Router(settings, cache).complete(request(model="openai/fake"))
    assert replayed.cache_hit and replayed.text == fresh.text


def test_an_echoed_key_reaches_no_run_file_and_not_trace(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setenv("OPENAI_API_KEY", KEY)
    monkeypatch.setenv("LERA_FLOW_TOKEN", TOKEN)
    monkeypatch.setattr(fake_env, "build_fake_env", lambda options: fake_env.FakeEnv(drop_probability=1.0, drop_places=1))
    out, cache = tmp_path / "run", tmp_path / "cache"
    with FakeOpenAIServer(echoing) as server:
        code = main(["run", "--env", "fake", "--pipeline", "ra", "--model", "openai/fake-vlm",
                     "--api-base", server.url, "--tasks", "1",
                     "--runs", "1", "--jobs", "1", "--retries", "0", "--cache-dir", str(cache), "--no-progress",
                     "--out", str(out)])
        assert server.chat_requests  # the model was asked (and echoed)
    assert code == 0
    assert main(["trace", str(out), "--task", "1", "--run", "0"]) == 0
    printed = capsys.readouterr().out
    assert MASK in (out / "episodes.jsonl").read_text()
    assert files_containing(tmp_path, KEY, TOKEN) == []
    assert KEY not in printed and TOKEN not in printed


def test_replan_json_masks_an_echoed_key(monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setenv("OPENAI_API_KEY", KEY)
    with FakeOpenAIServer(echoing) as server:
        code = main(["replan", "--pipeline", "ra", "--model", "openai/x", "--api-base", server.url,
                     "--instruction", TASKS[0].instruction, "--plan", PLAN, "--cache-mode", "off",
                     "--retries", "0", "--json"])
    printed = capsys.readouterr().out
    assert code == 0 and MASK in printed
    assert KEY not in printed


def test_the_service_never_hands_its_token_or_key_to_a_robot(tmp_path: Path) -> None:
    pytest.importorskip("fastapi")
    from lera_flow.service.app import create_app
    from lera_flow.service.settings import ServiceSettings
    from tests.servers import ThreadedServer

    with FakeOpenAIServer(echoing) as model:
        settings = ServiceSettings(
            token=TOKEN, default_model="openai/fake-vlm", trace_path=str(tmp_path / "trace.jsonl"),
            router=RouterSettings(api_base=model.url, api_key=KEY, retries=0, cache_mode="record",  # type: ignore[arg-type]
                                  cache_dir=str(tmp_path / "cache")),
        )
        with ThreadedServer(create_app(settings)) as server:
            answer = httpx.post(server.url + "/v1/replan", headers={"Authorization": f"Bearer {TOKEN}"},
                                json={"pipeline": "ra", "instruction": TASKS[0].instruction, "plan": PLAN,
                                      "failed_action": 1}, timeout=30)
    assert answer.status_code == 200, answer.text
    body = json.loads(answer.text)
    assert MASK in body["stages"][0]["raw_output"]
    assert KEY not in answer.text and TOKEN not in answer.text
    assert files_containing(tmp_path, KEY, TOKEN) == []
