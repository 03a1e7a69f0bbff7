"""Trace lines: whole JSON lines under concurrency, no secrets, sane request ids."""

from __future__ import annotations

import json
import threading
from pathlib import Path

import pytest

from lera_flow.errors import StorageError
from lera_flow.service.traces import TraceLog, new_request_id

TOKEN = "trace-test-token-0123456789"


def test_lines_stay_whole_when_threads_write_at_once(tmp_path: Path) -> None:
    log = TraceLog(str(tmp_path / "t" / "trace.jsonl"))
    payload = "a plan of words " * 25

    def write(n: int) -> None:
        for i in range(50):
            log.write({"thread": n, "i": i, "payload": payload})

    threads = [threading.Thread(target=write, args=(n,)) for n in range(8)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    log.close()
    lines = (tmp_path / "t" / "trace.jsonl").read_text().splitlines()
    assert len(lines) == 400 and all(json.loads(line)["payload"] == payload for line in lines)


def test_secrets_never_reach_the_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("OPENAI_API_KEY", "sk-provider-key-abcdef123456")
    log = TraceLog(str(tmp_path / "trace.jsonl"), secrets=(TOKEN,))
    log.write({"message": f"Authorization: Bearer {TOKEN}", "other": "key sk-provider-key-abcdef123456"})
    log.close()
    text = (tmp_path / "trace.jsonl").read_text()
    assert TOKEN not in text and "sk-provider-key" not in text and "***" in text


def test_long_texts_are_cut_before_they_are_written(tmp_path: Path) -> None:
    log = TraceLog(str(tmp_path / "trace.jsonl"))
    log.write({"instruction": "w" * 50_000, "status": 200})
    log.close()
    line = json.loads((tmp_path / "trace.jsonl").read_text())
    assert line["instruction"] == "w" * 500 + "... (50,000 chars)" and line["status"] == 200


def test_an_unwritable_trace_file_is_a_storage_error(tmp_path: Path) -> None:
    (tmp_path / "file").write_text("")
    with pytest.raises(StorageError, match="open the trace file"):
        TraceLog(str(tmp_path / "file" / "trace.jsonl"))


def test_a_caller_s_request_id_is_kept_only_when_it_is_sane() -> None:
    assert new_request_id(b"robot-7.call_12") == "robot-7.call_12"
    for bad in (b"with space", b"x" * 65, b"new\nline", None):
        made = new_request_id(bad)
        assert len(made) == 16 and made.isalnum()
