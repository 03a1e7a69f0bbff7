"""A remote environment's action schema travels in ``EnvInfo.action_schema_yaml``: a schema the
client has never seen runs end to end, a wrong or oversized one is a one-line ``RemoteEnvError``,
a name-only (old) server gets a built-in schema or a refusal, and no schema file of the client
is ever opened for it. The cache identity hashes the schema by its content."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Iterator

import pytest

from lera_flow import resources
from lera_flow.action_schemas.schema_file import load_action_schema, parse_action_schema
from lera_flow.envs.remote.env import RemoteEnv
from lera_flow.envs.remote.options import RemoteOptions
from lera_flow.envs.remote.protocol import MAX_SCHEMA_CHARS, EnvInfo
from lera_flow.envs.remote.server import create_env_app, info_of
from lera_flow.errors import ActionSchemaError, RemoteEnvError, UsageError
from lera_flow.evaluation.harness import execute_run
from lera_flow.evaluation.run_spec import RunSpec
from lera_flow.evaluation.runtime import load_run_pipeline
from tests.agent.fake_env import FakeEnv
from tests.envs.remote.hostile import HostileEnvServer
from tests.servers import ThreadedServer

GLASS = "The table is made of glass; nothing may be thrown."
TABLETOP = (resources.shipped_dir("action_schemas") / "tabletop.yaml").read_text()
NEVER_SEEN = TABLETOP.replace("name: tabletop", "name: never-seen", 1).replace(
    "key_facts:", f"key_facts:\n  - {json.dumps(GLASS)}", 1)

_opened: list[str] | None = None


def _audit(event: str, args: tuple) -> None:
    if _opened is not None and event in ("open", "os.scandir", "os.listdir") and args and args[0] is not None:
        _opened.append(str(args[0]))


sys.addaudithook(_audit)


@pytest.fixture
def opened_files() -> Iterator[list[str]]:
    """Every file and folder this process opens or lists while the test runs."""
    global _opened
    _opened = []
    try:
        yield _opened
    finally:
        _opened = None


@pytest.fixture
def decoy(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A client-side schema of the server's name on the client's search path (it must not be read)."""
    folder = tmp_path / "client" / "action_schemas"
    folder.mkdir(parents=True)
    (folder / "never-seen.yaml").write_text(TABLETOP.replace("name: tabletop", "name: never-seen", 1))
    monkeypatch.setenv("LERA_FLOW_PATH", str(tmp_path / "client"))
    return folder


def remote(url: str) -> RemoteEnv:
    return RemoteEnv(RemoteOptions(url=url, connect_retries=0))


def schema_files(paths: list[str], *folders: Path) -> list[str]:
    shipped = resources.shipped_dir("action_schemas")
    return [p for p in paths if any(Path(p).resolve().is_relative_to(f.resolve()) for f in (shipped, *folders))]


def test_a_schema_the_client_has_never_seen_runs_end_to_end(
    tmp_path: Path, decoy: Path, opened_files: list[str]
) -> None:
    info = EnvInfo(name="fake", action_schema="never-seen", action_schema_yaml=NEVER_SEEN, hints=True)
    with ThreadedServer(create_env_app(lambda: FakeEnv(drop_probability=1.0, drop_places=1), info)) as server:
        spec = RunSpec(env="remote", jobs=1, env_options={"url": server.url, "connect_retries": 0},
                       pipelines=["lera"], models=["reference"], tasks="1,2", runs=2, out=str(tmp_path / "run"),
                       progress=False, router={"cache_mode": "off"})  # type: ignore[arg-type]
        outcome = execute_run(spec)
        env = remote(server.url)
        try:
            pipeline = load_run_pipeline(spec, "lera", "reference", env.supplied_action_schema())
        finally:
            env.close()
    assert len(outcome.records) == 4 and outcome.summary.rows[0].metrics.SR.value == 100.0
    assert any(r.replans for r in outcome.records)  # plans were parsed with the schema it sent
    resolved = json.loads((tmp_path / "run" / "run.json").read_text())["resolved_pipelines"]["lera @ reference"]
    sent = parse_action_schema(NEVER_SEEN, "x")
    assert resolved["action_schema"] == "never-seen"
    assert resolved["action_schema_sha256"] == sent.content_hash() == pipeline.schema_hash
    assert any(GLASS in text for text in map(str, pipeline.schema_texts.values()))
    assert schema_files(opened_files, decoy) == []  # neither the decoy nor a shipped schema was read


def test_the_cache_identity_hashes_a_remote_schema_by_its_content(tmp_path: Path) -> None:
    spec = RunSpec(env="remote", pipelines=["ra"], models=["reference"], out=str(tmp_path))
    one = parse_action_schema(NEVER_SEEN, "x")
    other = parse_action_schema(NEVER_SEEN.replace(GLASS, "The table is made of oak."), "x")
    hashes = {load_run_pipeline(spec, "ra", "reference", s).schema_hash for s in (one, other)}
    assert one.name == other.name and len(hashes) == 2
    assert load_run_pipeline(spec, "ra", "reference", "tabletop").schema_hash not in hashes


@pytest.mark.parametrize(("text", "says"), [
    ("name: never-seen\nactions: [\n", "YAML syntax error"),
    (NEVER_SEEN.replace("ends_with:", "ends_whith:", 1), "unknown key 'ends_whith'"),
    ("name: never-seen\nactions: {}\nx: &a [1]\ny: *a\n", "alias"),
    ("- just\n- a list\n", "must be a mapping"),
    (TABLETOP, "the schema it sent is called 'tabletop'"),
])
def test_a_malformed_schema_is_a_one_line_remote_env_error(text: str, says: str, opened_files: list[str]) -> None:
    with HostileEnvServer(action_schema="never-seen", action_schema_yaml=text) as server:
        with pytest.raises(RemoteEnvError, match="GET /v1/env: ") as err:
            remote(server.url).supplied_action_schema()  # reads /v1/env
    message = str(err.value)
    assert says in message and "\n" not in message and len(message) < 600
    assert schema_files(opened_files) == []


def test_an_oversized_schema_is_refused_before_it_is_read(opened_files: list[str]) -> None:
    huge = NEVER_SEEN + "# " + "x" * MAX_SCHEMA_CHARS + "\n"
    with HostileEnvServer(action_schema="never-seen", action_schema_yaml=huge) as server:
        with pytest.raises(RemoteEnvError, match=r"not a valid EnvInfo \(action_schema_yaml: String should have "
                                                 f"at most {MAX_SCHEMA_CHARS} characters"):
            remote(server.url).supplied_action_schema()
    assert schema_files(opened_files) == []


def test_a_name_only_server_gets_the_built_in_schema_with_a_note(capsys: pytest.CaptureFixture[str]) -> None:
    with HostileEnvServer(action_schema="virtualhome") as server:
        env = remote(server.url)
        assert env.supplied_action_schema().content_hash() == load_action_schema("virtualhome").content_hash()
    note = capsys.readouterr().err
    assert "sent only the name of its action schema; using the built-in 'virtualhome'" in note
    assert "deprecated" in note and note.count("\n") == 1


def test_a_name_only_server_with_a_name_not_built_in_is_refused(decoy: Path, opened_files: list[str]) -> None:
    with HostileEnvServer(action_schema="never-seen") as server:
        with pytest.raises(RemoteEnvError, match="names its action schema 'never-seen' without sending it .* "
                                                 "the server must send the schema itself"):
            remote(server.url).supplied_action_schema()
    assert [p for p in opened_files if Path(p).resolve().is_relative_to(decoy.resolve())] == []


def test_serve_env_sends_the_schema_text_and_refuses_a_wrong_one_at_start() -> None:
    from lera_flow.envs import get_entry

    info = info_of(get_entry("tabletop"))
    assert parse_action_schema(info.action_schema_yaml or "", "x").content_hash() == \
        load_action_schema("tabletop").content_hash()
    with pytest.raises(ActionSchemaError, match="action_schema_yaml:"):
        create_env_app(FakeEnv, EnvInfo(name="f", action_schema="never-seen", action_schema_yaml="name: [\n"))
    with pytest.raises(UsageError, match="make the two agree"):
        create_env_app(FakeEnv, EnvInfo(name="f", action_schema="other", action_schema_yaml=NEVER_SEEN))
