"""``lera-flow run --env remote`` against ``lera-flow serve-env tabletop`` in another process.

The episode records equal those of the in-process tabletop for the same
seeds (frames, hints and all); a server killed mid-run ends the episodes it
was needed for with ``env_error`` (a frozen one at the call timeout), and
``--resume`` completes the run once the server is back.
"""

from __future__ import annotations

import json
import signal
from pathlib import Path
from typing import Iterator

import pytest

from lera_flow.cli import main
from lera_flow.envs.remote.env import RemoteEnv
from lera_flow.evaluation.episode_log import EpisodeStore
from lera_flow.evaluation.harness import execute_run
from lera_flow.evaluation.run_spec import RunSpec
from tests.evaluation.independent import strip_timing
from tests.servers import ServerProcess

SCENARIOS = ["--tasks", "1,3", "--runs", "2"]
ENV_FIELDS = ("env", "env_options")


@pytest.fixture(scope="module")
def tabletop_server() -> Iterator[ServerProcess]:
    server = ServerProcess("serve-env", "tabletop", "--max-sessions", "4").start(health="/v1/env")
    yield server
    assert server.stop() == 0, server.stderr


def same_scenarios(run_dir: Path) -> list[dict]:
    """The run's records (as ``--resume`` reads them: an episode run again replaces its
    ``env_error`` line) without timing and without the environment's name and options."""
    records = sorted(EpisodeStore(run_dir).load(), key=lambda r: r.key)
    return [{k: v for k, v in strip_timing(json.loads(r.model_dump_json())).items() if k not in ENV_FIELDS}
            for r in records]


def test_remote_tabletop_records_equal_in_process_tabletop(tabletop_server: ServerProcess, tmp_path: Path) -> None:
    common = ["--pipeline", "none", "lera", "--model", "reference", *SCENARIOS, "--cache-mode", "off",
              "--no-progress", "--save-frames"]
    assert main(["run", "--env", "tabletop", "--out", str(tmp_path / "local"), *common]) == 0
    assert main(["run", "--env", "remote", "--env-opt", f"url={tabletop_server.url}",
                 "--out", str(tmp_path / "remote"), *common]) == 0
    local, remote = same_scenarios(tmp_path / "local"), same_scenarios(tmp_path / "remote")
    assert len(local) == 8 and remote == local
    assert any(e["replans"] for e in remote)  # replans happened, with frames and hints over HTTP
    frames = {p.name for p in (tmp_path / "remote" / "frames").iterdir()}
    assert frames == {p.name for p in (tmp_path / "local" / "frames").iterdir()} and frames
    first = json.loads((tmp_path / "remote" / "episodes.jsonl").read_text().splitlines()[0])
    assert first["env"] == "remote" and first["env_options"]["url"] == tabletop_server.url


def request(url: str, out: Path, **kw: object) -> RunSpec:
    return RunSpec(env="remote", jobs=1, env_options={"url": url, "connect_retries": 0, "timeout_s": 10.0},
                      pipelines=["none"], models=["reference"], tasks="1,2,3", runs=2, out=str(out),
                      progress=False, **kw)  # type: ignore[arg-type]


def test_a_server_killed_mid_run_gives_env_error_and_resume_completes(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    server = ServerProcess("serve-env", "tabletop").start(health="/v1/env")
    port = int(server.url.rsplit(":", 1)[1])
    executed = [0]
    real_execute = RemoteEnv.execute

    def execute(self: RemoteEnv, action):  # type: ignore[no-untyped-def]
        executed[0] += 1
        if executed[0] == 12:  # inside the third episode: the server dies under us
            server.stop(signal.SIGKILL)
        return real_execute(self, action)

    monkeypatch.setattr(RemoteEnv, "execute", execute)
    try:
        first = execute_run(request(server.url, tmp_path / "run"))
    finally:
        server.kill()
    monkeypatch.setattr(RemoteEnv, "execute", real_execute)
    failures = [r.failure for r in first.records]
    assert failures.count("env_error") == first.infrastructure_failures >= 4
    cut = next(r for r in first.records if r.failure == "env_error")
    assert cut.steps and cut.end_reason == "env_error" and "cannot connect" in cut.failure_message
    assert all(r.failure != "env_error" for r in first.records[: first.records.index(cut)])
    assert all(r.failure == "env_error" for r in first.records[first.records.index(cut):])

    restarted = ServerProcess("serve-env", "tabletop", port=port).start(health="/v1/env")  # same address
    try:
        resumed = execute_run(request(server.url, tmp_path / "run", resume=True))
    finally:
        assert restarted.stop() == 0, restarted.stderr
    assert resumed.new_episodes == failures.count("env_error")
    assert not any(r.failure == "env_error" for r in resumed.records) and len(resumed.records) == 6
    lines = (tmp_path / "run" / "episodes.jsonl").read_text().splitlines()
    assert len(lines) == 6 + resumed.new_episodes  # the env_error lines stay; the new ones win
    local = execute_run(RunSpec(env="tabletop", jobs=1, pipelines=["none"], models=["reference"], tasks="1,2,3",
                                runs=2, out=str(tmp_path / "local"), progress=False))
    assert same_scenarios(tmp_path / "run") == same_scenarios(tmp_path / "local")
    assert local.summary.rows[0].metrics.SR.value == resumed.summary.rows[0].metrics.SR.value


def test_a_frozen_server_ends_the_episode_at_the_call_timeout(
    tabletop_server: ServerProcess, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    resets = [0]
    real_reset = RemoteEnv.reset

    def reset(self: RemoteEnv, task_id: int, run: int):  # type: ignore[no-untyped-def]
        resets[0] += 1
        if resets[0] == 2:  # the episode's own reset (the first one warms the scene up)
            tabletop_server.proc.send_signal(signal.SIGSTOP)  # type: ignore[union-attr]
        return real_reset(self, task_id, run)

    monkeypatch.setattr(RemoteEnv, "reset", reset)
    try:
        outcome = execute_run(RunSpec(
            jobs=1, env="remote", env_options={"url": tabletop_server.url, "timeout_s": 0.5},
            pipelines=["none"], models=["reference"], tasks="1", runs=1, out=str(tmp_path / "frozen"),
            progress=False))
    finally:
        tabletop_server.proc.send_signal(signal.SIGCONT)  # type: ignore[union-attr]
    assert [r.failure for r in outcome.records] == ["env_error"]
    assert "no answer within 0.5 s" in outcome.records[0].failure_message
    assert outcome.records[0].steps == ()
