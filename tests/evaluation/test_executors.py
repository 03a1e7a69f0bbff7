"""Executors: the same records every way (one process, processes x threads, Ray); the run-wide
concurrency limit and budget hold; Ctrl-C, SIGTERM, SIGKILL and a dead parent leave no process."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from lera_flow.cli import main
from lera_flow.envs.tabletop.tasks import TASKS
from tests.evaluation.independent import comparable_episodes, comparable_summary
from tests.evaluation.processes import descendants, kill_all, wait_gone
from tests.fakeserver import FakeOpenAIServer, FakeReply

ROOT = Path(__file__).resolve().parents[2]
PLANS = {task.instruction: str(task.plan) for task in TASKS}


def ground_truth(delay_s: float = 0.0):  # type: ignore[no-untyped-def]
    """A model that answers each replan with its task's ground-truth plan (after a delay)."""

    def reply(request):  # type: ignore[no-untyped-def]
        text = request.all_text()
        found = [(text.rfind(instruction), plan) for instruction, plan in PLANS.items() if instruction in text]
        plan = max(found)[1] if found else "[done()]"  # the task itself comes after the few-shot examples
        return FakeReply.of(f"New plan:\n{plan}", delay_s=delay_s)

    return reply


def run_args(out: Path, url: str, *extra: str, runs: int = 3, tasks: str = "1,2") -> list[str]:
    """Each episode makes exactly one call: the first place always drops, the answer repairs it."""
    return ["run", "--env", "tabletop", "--env-opt", "drop_probability=1", "--env-opt", "drop_places=1",
            "--pipeline", "ra", "--model", "openai/fake-vlm", "--tasks", tasks, "--runs", str(runs),
            "--api-base", url, "--retries", "0", "--timeout", "30", "--cache-mode", "off", "--no-progress",
            "--out", str(out), *extra]


@pytest.fixture
def model_server(monkeypatch):  # type: ignore[no-untyped-def]
    monkeypatch.setenv("OPENAI_API_KEY", "sk-loopback-only")
    with FakeOpenAIServer(ground_truth(0.2)) as server:
        yield server


def test_same_records_with_one_process_processes_and_threads_and_ray(tmp_path, model_server) -> None:
    one = tmp_path / "one"
    assert main(run_args(one, model_server.url, "--jobs", "1", "--max-concurrency", "1")) == 0
    many = tmp_path / "many"
    assert main(run_args(many, model_server.url, "--jobs", "2", "--max-concurrency", "16")) == 0
    ray = tmp_path / "ray"
    assert main(run_args(ray, model_server.url, "--executor", "ray", "--jobs", "2",
                         "--max-concurrency", "16")) == 0
    assert comparable_episodes(one) == comparable_episodes(many) == comparable_episodes(ray)
    assert comparable_summary(one) == comparable_summary(many) == comparable_summary(ray)
    records = [json.loads(line) for line in (one / "episodes.jsonl").read_text().splitlines()]
    assert len(records) == 6 and all(r["success"] and len(r["replans"]) == 1 for r in records)


def test_the_concurrency_limit_holds_across_processes_and_threads(tmp_path, monkeypatch) -> None:
    monkeypatch.setenv("OPENAI_API_KEY", "sk-loopback-only")
    with FakeOpenAIServer(ground_truth(0.4)) as server:
        assert main(run_args(tmp_path / "r", server.url, "--jobs", "2", "--max-concurrency", "3",
                             runs=6)) == 0
        assert len(server.chat_requests) == 12
        assert server.peak_in_flight == 3  # 4 episode threads, but never more than 3 calls at once


@pytest.mark.parametrize("executor", ["local", "ray"])
def test_max_calls_holds_exactly_across_workers(tmp_path, model_server, executor: str) -> None:
    code = main(run_args(tmp_path / executor, model_server.url, "--executor", executor, "--jobs", "2",
                         "--max-concurrency", "4", "--max-calls", "5", runs=5))
    assert code == 1  # the episodes past the budget end in budget_exceeded
    assert len(model_server.chat_requests) == 5
    records = [json.loads(l) for l in (tmp_path / executor / "episodes.jsonl").read_text().splitlines()]
    assert sum(r["failure"] == "budget_exceeded" for r in records) == 10 - 5


def _start(out: Path, *extra: str) -> subprocess.Popen[bytes]:
    command = [sys.executable, "-m", "lera_flow", "run", "--env", "tabletop", "--pipeline", "none", "lera",
               "--model", "reference", "--tasks", "1,2,4,8", "--runs", "5", "--jobs", "2",
               "--cache-mode", "off", "--no-progress", "--out", str(out), *extra]
    return subprocess.Popen(command, cwd=ROOT, start_new_session=True, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE)


def _wait_for_lines(proc: subprocess.Popen[bytes], out: Path, lines: int) -> set[int]:
    deadline = time.monotonic() + 180
    while time.monotonic() < deadline and proc.poll() is None:
        path = out / "episodes.jsonl"
        if path.exists() and path.read_bytes().count(b"\n") >= lines:
            return descendants(proc.pid)
        time.sleep(0.05)
    raise AssertionError("the run finished (or never started) before it could be stopped")


@pytest.mark.parametrize("executor", ["local", "ray"])
def test_sigterm_behaves_like_ctrl_c_and_leaves_no_process(tmp_path, executor: str) -> None:
    out = tmp_path / "run"
    proc = _start(out, "--executor", executor)
    children = _wait_for_lines(proc, out, 3)
    assert children  # workers (and the fork server, or Ray's processes) exist
    started = time.monotonic()
    proc.send_signal(signal.SIGTERM)  # the parent only, as a supervisor would
    try:
        assert proc.wait(timeout=30) == 130
        left = wait_gone(children, max(0.5, 5.0 - (time.monotonic() - started)) if executor == "local" else 20.0)
        assert not left, f"still running after SIGTERM: {sorted(left)}"
    finally:
        kill_all(children)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is False and summary["episodes"] >= 3


def test_workers_exit_when_the_parent_dies(tmp_path) -> None:
    out = tmp_path / "run"
    proc = _start(out)
    children = _wait_for_lines(proc, out, 3)
    os.kill(proc.pid, signal.SIGKILL)  # only the parent
    proc.wait(timeout=30)
    try:
        assert not wait_gone(children, 5.0)
    finally:
        kill_all(children)


def test_a_local_ray_started_by_a_run_dies_with_it_on_kill_9(tmp_path) -> None:
    """Ray's agents (DashboardAgent, RuntimeEnvAgent) would otherwise linger 60 s after a kill -9."""
    out = tmp_path / "run"
    proc = _start(out, "--executor", "ray")
    children = _wait_for_lines(proc, out, 2)
    os.kill(proc.pid, signal.SIGKILL)  # only the parent
    proc.wait(timeout=30)
    try:
        left = wait_gone(children, 15.0)
        names = sorted(Path(f"/proc/{pid}/cmdline").read_bytes()[:40] for pid in left
                       if Path(f"/proc/{pid}/cmdline").exists())
        assert not left, f"still running after kill -9 of the run: {names}"
    finally:
        kill_all(children)


def test_sigkill_then_resume_on_ray_equals_an_uninterrupted_run(tmp_path) -> None:
    killed = tmp_path / "killed"
    proc = _start(killed, "--executor", "ray")
    children = _wait_for_lines(proc, killed, 4)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(timeout=30)
    kill_all(children | descendants(proc.pid))
    done = subprocess.run([sys.executable, "-m", "lera_flow", "run", "--env", "tabletop", "--pipeline", "none",
                           "lera", "--model", "reference", "--tasks", "1,2,4,8", "--runs", "5", "--jobs", "2",
                           "--cache-mode", "off", "--no-progress", "--out", str(killed), "--resume",
                           "--executor", "ray"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    full = tmp_path / "full"
    subprocess.run([sys.executable, "-m", "lera_flow", "run", "--env", "tabletop", "--pipeline", "none", "lera",
                    "--model", "reference", "--tasks", "1,2,4,8", "--runs", "5", "--jobs", "2", "--cache-mode",
                    "off", "--no-progress", "--out", str(full)], cwd=ROOT, check=True, capture_output=True,
                   timeout=300)
    assert comparable_summary(killed) == comparable_summary(full)
    assert comparable_episodes(killed) == comparable_episodes(full)


def test_a_second_writer_of_the_same_run_directory_is_refused(tmp_path) -> None:
    out = tmp_path / "run"
    proc = _start(out)
    children = _wait_for_lines(proc, out, 1)
    try:
        second = subprocess.run([sys.executable, "-m", "lera_flow", "run", "--env", "tabletop", "--pipeline",
                                 "none", "lera", "--model", "reference", "--tasks", "1,2,4,8", "--runs", "5",
                                 "--cache-mode", "off", "--no-progress", "--out", str(out), "--resume"],
                                cwd=ROOT, capture_output=True, text=True, timeout=120)
        assert second.returncode == 2
        assert f"PID {proc.pid}" in second.stderr and "another lera-flow run" in second.stderr
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
        kill_all(children)
