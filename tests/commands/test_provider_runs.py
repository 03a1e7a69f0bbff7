"""Each provider family end to end from the command line, against its loopback fake.

A ``replan`` (image checked byte for byte in the family's native form) and a
two-episode ``run`` per family; a run whose calls all end in 429 counts no
episode, says it is incomplete, and ``--resume`` against the healed fake
completes it.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from lera_flow.cli import main
from tests.agent import fake_env as fake_env_module
from tests.agent.fake_env import TASKS, FakeEnv, pairs_plan
from tests.provider_fakes import ProviderFake, Reply, WireRequest, rate_limited
from tests.router.builders import PNG
from tests.router.test_wire import CANARIES, MODELS

PLANS = {instruction: str(pairs_plan(pairs)) for instruction, _, pairs in TASKS.values()}
CUBE_PLAN = "locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'), done()"


def planner(request: WireRequest) -> Reply:
    """The fake env's correct plan for the task the prompt is about (its last instruction)."""
    text = request.all_text()
    found = [(text.rfind(i), p) for i, p in PLANS.items() if i in text]
    return Reply(text=f"The block fell.\n{max(found)[1]}" if found else "done()")


@pytest.fixture(autouse=True)
def _setup(monkeypatch: pytest.MonkeyPatch) -> None:
    for name, value in CANARIES.items():
        monkeypatch.setenv(name, value)
    monkeypatch.delenv("AZURE_API_BASE", raising=False)
    monkeypatch.setenv("AZURE_API_VERSION", "2024-06-01")
    # tasks 1 and 2, run 0: the first place drops, so each episode replans once
    monkeypatch.setattr(fake_env_module, "build_fake_env",
                        lambda options: FakeEnv(drops={(1, 0): {0}, (2, 0): {0}}))


def run_args(out: Path, fake: ProviderFake, family: str, *extra: str) -> list[str]:
    return ["run", "--env", "fake", "--jobs", "1", "--pipeline", "lera", "--model", MODELS[family],
            "--api-base", fake.url, "--tasks", "1,2", "--runs", "1", "--out", str(out), "--cache-mode", "off",
            "--no-progress", "--retries", "1", "--max-concurrency", "1", *extra]


@pytest.mark.parametrize("family", list(MODELS))
def test_replan_and_a_two_episode_run(family: str, tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    frame = tmp_path / "frame.png"
    frame.write_bytes(PNG)
    with ProviderFake(family, planner) as fake:
        code = main(["replan", "--instruction", "put the cyan block in the red bowl", "--image", str(frame),
                     "--plan", CUBE_PLAN, "--failed", "4", "--model", MODELS[family], "--api-base", fake.url,
                     "--objects", "cyan block,red bowl", "--cache-mode", "off", "--json"])
        result = json.loads(capsys.readouterr().out)
        assert code == 0, result
        assert [wire.images for wire in fake.requests] == [[PNG], [], []]  # Look sees the frame; Explain, Replan do not
        assert main(run_args(tmp_path / "run", fake, family)) == 0
        out = capsys.readouterr().out
        calls = fake.requests[3:]
    assert [a["name"] for a in result["plan"]["actions"]] == ["locate", "pick", "locate", "place", "done"]
    assert "2/2 episodes counted" in out and "INCOMPLETE" not in out
    assert len(calls) == 6 and all(c.images[0].startswith(b"\x89PNG") for c in calls[::3])
    episodes = [json.loads(line) for line in (tmp_path / "run" / "episodes.jsonl").read_text().splitlines()]
    assert [e["success"] for e in episodes] == [True, True]
    for wire in fake.requests:
        assert not any(c in repr(wire.headers) + repr(wire.query) for c in CANARIES.values())


def test_a_run_of_429s_counts_nothing_and_resume_completes_it(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    with ProviderFake("openai", rate_limited(0.01)) as fake:
        assert main(run_args(tmp_path / "r", fake, "openai")) == 1
        out = capsys.readouterr().out
        assert "0/2 episodes counted" in out and "INCOMPLETE: 2 missing (2 provider_error)" in out
        summary = json.loads((tmp_path / "r" / "summary.json").read_text())
        assert summary["complete"] is False and summary["missing"] == {"provider_error": 2}
        assert [row["episodes"] for row in summary["rows"]] == [0]
        assert "INCOMPLETE: 2 missing (2 provider_error)" in (tmp_path / "r" / "summary.md").read_text()
        failed_calls = len(fake.requests)
        fake.set_default(planner)
        assert main([*run_args(tmp_path / "r", fake, "openai"), "--resume"]) == 0
        out = capsys.readouterr().out
        assert len(fake.requests) - failed_calls == 6  # exactly the two missing episodes ran again
    assert "2/2 episodes counted (2 run now)" in out and "INCOMPLETE" not in out
    summary = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert summary["complete"] is True and summary["missing"] == {}
    assert summary["rows"][0]["episodes"] == 2 and summary["rows"][0]["successes"] == 2


def test_a_budget_with_an_unknown_price_is_refused(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    with ProviderFake("openai-compatible", planner) as fake:
        assert main(run_args(tmp_path / "b", fake, "openai-compatible", "--budget", "1")) == 2
        err = capsys.readouterr().err
        assert fake.requests == []
    assert "--budget 1 cannot stop a run whose cost is unknown for hosted_vllm/llava-1.6" in err
    assert "--price hosted_vllm/llava-1.6=IN,OUT" in err and "--max-calls" in err


def test_a_budget_with_a_given_price_stops_on_time(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    model = MODELS["openai-compatible"]
    with ProviderFake("openai-compatible", planner) as fake:
        # 12 + 5 tokens at $1000 per million: $0.017 a call; three calls pass $0.05
        code = main(run_args(tmp_path / "p", fake, "openai-compatible", "--budget", "0.05",
                             "--price", f"{model}=1000,1000"))
        out = capsys.readouterr().out
        calls = len(fake.requests)
    assert code == 1 and calls == 3
    assert "| $0.0510 |" in out  # the terminal's table shows the cost
    summary = json.loads((tmp_path / "p" / "summary.json").read_text())
    assert summary["missing"] == {"budget_exceeded": 1} and summary["rows"][0]["usage"]["cost_usd"] == pytest.approx(0.051)


def test_an_unknown_price_is_named_before_the_run(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    with ProviderFake("openai-compatible", planner) as fake:
        assert main(run_args(tmp_path / "n", fake, "openai-compatible")) == 0
    err = capsys.readouterr().err
    assert f"note: the cost of {MODELS['openai-compatible']} is unknown" in err
