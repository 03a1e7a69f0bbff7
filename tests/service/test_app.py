"""``lera-flow serve`` end to end: a real uvicorn child process on 127.0.0.1, the real client and curl.

The replan a robot gets over HTTP equals the in-process ``lera_flow.replan``;
refusals carry the library's error class names (401, 413, 422, 404); the
trace has one line per request and no secret; a recorded cache replays
offline in a second server; the OpenAPI page lists both body formats.
"""

from __future__ import annotations

import base64
import json
import shutil
import subprocess
from pathlib import Path
from typing import Iterator

import httpx
import pytest

import lera_flow
import lera_flow.images
from lera_flow.action_schemas.plan import Action
from lera_flow.client import ReplanClient
from lera_flow.errors import CacheMiss, ImageError, PipelineError, ServiceAuthError, UsageError
from lera_flow.pipeline.api import replan_result
from tests.fakeserver import FakeOpenAIServer
from tests.pipeline.test_runner import vlm_reply
from tests.servers import ROOT, ServerProcess

TOKEN = "test-service-token-0123456789"
VLM_KEY = "sk-fake-vlm-key-for-the-loopback"
INSTRUCTION = "put the cyan block in the red bowl"
PLAN = "locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'), done()"
FRAME = ROOT / "docs" / "frames" / "tabletop_after_drop.png"
BAD = ROOT / "tests" / "bad_inputs" / "images"
MAX_MB = 1


@pytest.fixture(scope="module")
def vlm() -> Iterator[FakeOpenAIServer]:
    with FakeOpenAIServer(vlm_reply) as server:
        yield server


@pytest.fixture(scope="module")
def workdir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("serve")


def serve_args(vlm: FakeOpenAIServer, workdir: Path, mode: str, trace: str) -> list[str]:
    return ["--model", "openai/fake-vlm", "--api-base", vlm.url, "--cache-mode", mode,
            "--cache-dir", str(workdir / "cache"), "--retries", "0", "--max-request-mb", str(MAX_MB),
            "--trace", str(workdir / trace)]


@pytest.fixture(scope="module")
def service(vlm: FakeOpenAIServer, workdir: Path) -> Iterator[ServerProcess]:
    server = ServerProcess("serve", *serve_args(vlm, workdir, "record", "trace.jsonl"),
                           env={"LERA_FLOW_TOKEN": TOKEN, "OPENAI_API_KEY": VLM_KEY}).start()
    yield server
    assert server.stop() == 0, server.stderr  # SIGTERM: a clean drain


@pytest.fixture
def client(service: ServerProcess) -> Iterator[ReplanClient]:
    with ReplanClient(service.url, token=TOKEN, retries=0) as c:
        yield c


def comparable(stages: object) -> list[tuple]:
    return [(s.stage, s.uses, s.model, s.messages_sha256, s.prompt_text, s.raw_output, s.attempts,
             s.parse_errors, s.prompt_tokens, s.completion_tokens) for s in stages]  # type: ignore[attr-defined]


def test_a_replan_over_http_equals_the_in_process_replan(
    client: ReplanClient, vlm: FakeOpenAIServer, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("OPENAI_API_KEY", VLM_KEY)
    remote = client.replan(instruction=INSTRUCTION, plan=PLAN, failed_action="place('red bowl')",
                           images=[FRAME], pipeline="lera", objects=["cyan block", "red bowl"])
    local_args = dict(instruction=INSTRUCTION, plan=PLAN, failed_action="place('red bowl')", image=FRAME,
                      pipeline="lera", model="openai/fake-vlm", objects=["cyan block", "red bowl"],
                      api_base=vlm.url, cache_mode="off", retries=0)
    local_plan = lera_flow.replan(**local_args)
    local = replan_result(**local_args)
    assert remote.new_plan() == local_plan == local.plan
    assert remote.actions[-1] == Action.of("done") and remote.plan.startswith("[locate('cyan block')")
    assert comparable(remote.stages) == comparable(local.stages)
    assert [s.stage for s in remote.stages] == ["look", "explain", "replan"]
    assert remote.usage.calls == 3 and remote.usage.prompt_tokens == sum(s.prompt_tokens for s in local.stages)
    assert remote.cost is None  # a local model is missing from litellm's cost map: unknown, not 0


def test_curl_multipart_with_an_index_gives_the_same_plan(service: ServerProcess, client: ReplanClient) -> None:
    curl = shutil.which("curl")
    if curl is None:
        pytest.skip("curl is not installed")
    done = subprocess.run(
        [curl, "-s", "-S", f"{service.url}/v1/replan", "-H", f"Authorization: Bearer {TOKEN}",
         "-F", f"instruction={INSTRUCTION}", "-F", f"plan={PLAN}", "-F", "failed_action=4",
         "-F", "objects=cyan block,red bowl", "-F", f"images=@{FRAME}", "-F", "pipeline=lera"],
        capture_output=True, text=True, timeout=120, check=True,
    )
    answer = json.loads(done.stdout)
    again = client.replan(instruction=INSTRUCTION, plan=PLAN, failed_action=4, images=[FRAME],
                          objects=["cyan block", "red bowl"])
    assert answer["plan"] == again.plan
    assert [Action.model_validate(a) for a in answer["actions"]] == again.actions
    assert answer["cache_hit"] is True and again.cache_hit is True  # the first test recorded these calls
    assert [s["messages_sha256"] for s in answer["stages"]] == [s.messages_sha256 for s in again.stages]


def test_a_missing_or_wrong_token_is_401(service: ServerProcess) -> None:
    body = {"instruction": INSTRUCTION, "plan": PLAN}
    for headers in ({}, {"Authorization": "Bearer not-the-token-at-all"}, {"Authorization": TOKEN}):
        answer = httpx.post(f"{service.url}/v1/replan", json=body, headers=headers, timeout=30)
        assert answer.status_code == 401
        assert answer.json()["error"]["type"] == "ServiceAuthError"
    assert httpx.get(f"{service.url}/v1/pipelines", timeout=30).status_code == 401
    assert httpx.get(f"{service.url}/v1/health", timeout=30).json()["status"] == "ok"  # open to probes
    with ReplanClient(service.url, token="a-wrong-token-of-some-length") as wrong:
        with pytest.raises(ServiceAuthError, match="wrong"):
            wrong.pipelines()


def test_an_oversized_body_is_413_by_length_or_while_it_streams(service: ServerProcess) -> None:
    headers = {"Authorization": f"Bearer {TOKEN}", "Content-Type": "application/json"}
    too_big = b"x" * (MAX_MB * 1024 * 1024 + 10_000)
    answer = httpx.post(f"{service.url}/v1/replan", content=too_big, headers=headers, timeout=30)
    assert answer.status_code == 413 and answer.json()["error"]["type"] == "RequestTooLarge"

    def chunks() -> Iterator[bytes]:  # no Content-Length: chunked transfer
        for start in range(0, len(too_big), 64 * 1024):
            yield too_big[start:start + 64 * 1024]

    answer = httpx.post(f"{service.url}/v1/replan", content=chunks(), headers=headers, timeout=30)
    assert answer.status_code == 413 and "limit is 1,048,576 bytes" in answer.json()["error"]["message"]


@pytest.mark.parametrize("name, says", [
    ("not_an_image.png", "is not an image"),
    ("truncated.png", "damaged PNG"),
    ("huge_20000x20000.png", "decompression bomb"),
])
def test_bad_images_are_422_with_a_clear_message(
    client: ReplanClient, service: ServerProcess, name: str, says: str
) -> None:
    with pytest.raises(ImageError, match=says) as info:
        client.replan(instruction=INSTRUCTION, plan=PLAN, failed_action=4, images=[BAD / name])
    assert info.value.status == 422  # type: ignore[attr-defined]
    with (BAD / name).open("rb") as fh:
        upload = httpx.post(f"{service.url}/v1/replan", headers={"Authorization": f"Bearer {TOKEN}"},
                            data={"instruction": INSTRUCTION, "plan": PLAN}, files={"images": fh}, timeout=30)
    assert upload.status_code == 422
    assert upload.json()["error"]["type"] == "ImageError" and says in upload.json()["error"]["message"]


def test_an_unknown_pipeline_is_404_with_did_you_mean(client: ReplanClient) -> None:
    with pytest.raises(PipelineError, match="Did you mean 'lera'") as info:
        client.replan(instruction=INSTRUCTION, plan=PLAN, failed_action=4, images=[FRAME], pipeline="lerra")
    assert info.value.status == 404 and info.value.suggestion == "lera"  # type: ignore[attr-defined]
    assert "lera" in [p.name for p in client.pipelines().pipelines]


def test_a_request_may_not_choose_the_api_base_or_a_key(service: ServerProcess) -> None:
    for field in ("api_base", "api_key"):
        answer = httpx.post(f"{service.url}/v1/replan", headers={"Authorization": f"Bearer {TOKEN}"},
                            json={"instruction": INSTRUCTION, "plan": PLAN, field: "http://elsewhere"}, timeout=30)
        assert answer.status_code == 422 and "the server's own" in answer.json()["error"]["message"]


def test_a_failed_action_index_outside_the_plan_is_422(client: ReplanClient) -> None:
    with pytest.raises(UsageError, match="failed_action 9: the plan has 5 actions") as info:
        client.replan(instruction=INSTRUCTION, plan=PLAN, failed_action=9, images=[FRAME])
    assert info.value.status == 422  # type: ignore[attr-defined]


def test_openapi_lists_both_body_formats_and_the_docs_page_answers(service: ServerProcess) -> None:
    schema = httpx.get(f"{service.url}/openapi.json", timeout=30).json()
    body = schema["paths"]["/v1/replan"]["post"]["requestBody"]["content"]
    assert set(body) == {"application/json", "multipart/form-data"}
    fields = schema["components"]["schemas"]["ReplanRequest"]["properties"]
    assert {"instruction", "plan", "failed_action", "objects", "pipeline", "model", "images"} <= set(fields)
    answer = schema["components"]["schemas"]["ReplanResponse"]["properties"]
    assert {"plan", "actions", "stages", "usage", "cost", "cache_hit"} <= set(answer)
    docs = httpx.get(f"{service.url}/docs", timeout=30)
    assert docs.status_code == 200 and "swagger" in docs.text.lower()


def test_the_recorded_cache_replays_offline_in_another_server(
    service: ServerProcess, vlm: FakeOpenAIServer, workdir: Path, client: ReplanClient
) -> None:
    instruction = INSTRUCTION + " (recorded for the replay test)"  # no other test sends it
    recorded = client.replan(instruction=instruction, plan=PLAN, failed_action=4, images=[FRAME])
    calls = sum(instruction in r.all_text() for r in vlm.chat_requests)
    with ServerProcess("serve", *serve_args(vlm, workdir, "replay", "replay-trace.jsonl"),
                       env={"LERA_FLOW_TOKEN": TOKEN, "OPENAI_API_KEY": VLM_KEY}) as replay:
        with ReplanClient(replay.url, token=TOKEN, retries=0) as offline:
            again = offline.replan(instruction=instruction, plan=PLAN, failed_action=4, images=[FRAME])
            with pytest.raises(CacheMiss, match="replay cache miss in stage 'look'") as miss:
                offline.replan(instruction="a task never recorded", plan=PLAN, failed_action=4, images=[FRAME])
        assert replay.stop() == 0
    assert again.plan == recorded.plan and again.cache_hit is True
    assert miss.value.status == 409  # type: ignore[attr-defined]
    assert calls > 0 and sum(instruction in r.all_text() for r in vlm.chat_requests) == calls  # replay called no model


def test_every_request_has_one_trace_line_without_secrets(service: ServerProcess, workdir: Path) -> None:
    request_id = "robot-42.request-7"
    answer = httpx.post(f"{service.url}/v1/replan", timeout=60,
                        headers={"Authorization": f"Bearer {TOKEN}", "X-Request-ID": request_id},
                        json={"instruction": INSTRUCTION, "plan": PLAN, "failed_action": 4,
                              "images": [base64.b64encode(FRAME.read_bytes()).decode()]})
    assert answer.status_code == 200 and answer.headers["x-request-id"] == request_id
    text = (workdir / "trace.jsonl").read_text()
    lines = [json.loads(line) for line in text.splitlines()]
    mine = [line for line in lines if line["request_id"] == request_id]
    assert len(mine) == 1 and mine[0]["status"] == 200 and mine[0]["path"] == "/v1/replan"
    frame = lera_flow.images.read_image_file(FRAME)
    assert mine[0]["images"] == [{"sha256": frame.sha256, "bytes": len(frame.png)}]
    assert {line["status"] for line in lines} >= {200, 401, 404, 413, 422}
    assert TOKEN not in text and VLM_KEY not in text
    assert base64.b64encode(FRAME.read_bytes()).decode()[:64] not in text  # images by hash only
