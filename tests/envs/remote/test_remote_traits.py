"""A remote server's own traits (``GET /v1/env``) reach the run through ``RemoteEnv.info()``:
its runs per task is the run's default ``--runs``, its Oracle policy the Oracle's."""

from __future__ import annotations

from pathlib import Path
from typing import Iterator

import pytest

from lera_flow.envs import get_entry
from lera_flow.envs.remote.env import RemoteEnv
from lera_flow.envs.remote.options import RemoteOptions
from lera_flow.envs.remote.protocol import EnvInfo
from lera_flow.envs.remote.server import create_env_app
from lera_flow.evaluation.harness import execute_run
from lera_flow.evaluation.run_spec import RunSpec
from tests.agent.fake_env import FakeEnv
from tests.servers import ThreadedServer

INFO = EnvInfo(name="fake", action_schema="tabletop", runs_per_task=3, oracle_policy="stop", hints=True)


@pytest.fixture
def served() -> Iterator[ThreadedServer]:
    with ThreadedServer(create_env_app(FakeEnv, INFO, max_sessions=2)) as server:
        yield server


def test_info_refines_the_remote_entry(served: ThreadedServer) -> None:
    env = RemoteEnv(RemoteOptions(url=served.url, connect_retries=0))
    try:
        traits = get_entry("remote").traits(env)
    finally:
        env.close()
    assert (traits.runs_per_task, traits.oracle_policy, traits.action_schema) == (3, "stop", "tabletop")
    assert get_entry("remote").traits().runs_per_task == 10  # the entry alone cannot know the server's


def test_a_run_without_runs_makes_the_servers_runs_per_task(served: ThreadedServer, tmp_path: Path) -> None:
    spec = RunSpec(env="remote", jobs=1, env_options={"url": served.url, "connect_retries": 0},
                   pipelines=["none"], models=["reference"], tasks="1,2", out=str(tmp_path / "run"),
                   progress=False)
    outcome = execute_run(spec)
    assert sorted(r.key[2:] for r in outcome.records) == [(t, r) for t in (1, 2) for r in range(3)]
    assert '"oracle_policy": "stop"' in (tmp_path / "run" / "run.json").read_text(encoding="utf-8")
