"""Filesystem and cache faults are one-line errors (exit 2) that name the path and what to do;
nothing half-written is left behind."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from lera_flow.atomic_files import remove_stale_temporaries, write_atomic
from lera_flow.cli import main
from lera_flow.errors import StorageError

ROOT = Path(__file__).resolve().parent.parent
ORACLE_RUN = ["run", "--env", "tabletop", "--pipeline", "none", "--tasks", "1", "--runs", "1", "--no-progress"]


def one_error_line(capsys: pytest.CaptureFixture[str]) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "Traceback" not in err[0], err
    return err[0]


def run_cli(*args: str, cwd: Path, preamble: str = "") -> subprocess.CompletedProcess[str]:
    program = f"import sys\n{preamble}\nfrom lera_flow.cli import main\nsys.exit(main(sys.argv[1:]))\n"
    return subprocess.run([sys.executable, "-c", program, *args], capture_output=True, text=True,
                          timeout=120, cwd=cwd)


def test_out_that_is_a_file(tmp_path: Path, capsys) -> None:
    (tmp_path / "taken").write_text("not a folder")
    assert main([*ORACLE_RUN, "--out", str(tmp_path / "taken")]) == 2
    assert "is a file, not a folder" in one_error_line(capsys)


def test_names_longer_than_255_characters(tmp_path: Path, capsys) -> None:
    assert main([*ORACLE_RUN, "--out", str(tmp_path / ("r" * 300))]) == 2
    assert "the limit is 255" in one_error_line(capsys)
    assert main(["cache", "export", str(tmp_path / ("c" * 300)), "--cache-dir", str(tmp_path / "cache")]) == 2
    assert "the limit is 255" in one_error_line(capsys)


@pytest.mark.parametrize("name", ["run.json", "episodes.jsonl"])
def test_run_files_that_are_directories(tmp_path: Path, capsys, name: str) -> None:
    out = tmp_path / "run"
    assert main([*ORACLE_RUN, "--out", str(out)]) == 0
    capsys.readouterr()
    target = out / name
    target.unlink()
    target.mkdir()
    assert main([*ORACLE_RUN, "--out", str(out), "--resume"]) == 2
    line = one_error_line(capsys)
    assert name in line and ("directory" in line or "not a lera-flow run" in line)


def test_a_corrupt_cache_says_how_to_rebuild_it(tmp_path: Path, capsys) -> None:
    cache = tmp_path / "cache"
    cache.mkdir()
    (cache / "cache.db").write_bytes(b"this is not sqlite" * 100)
    assert main(["cache", "stats", "--cache-dir", str(cache)]) == 2
    line = one_error_line(capsys)
    assert "damaged" in line and f"rm -r {cache}" in line


def test_reading_a_cache_that_does_not_exist_creates_nothing(tmp_path: Path, capsys) -> None:
    assert main(["cache", "stats", "--cache-dir", str(tmp_path / "none")]) == 0
    assert "entries:   0" in capsys.readouterr().out
    hints = Path(__file__).resolve().parents[1] / "docs" / "examples" / "hints.json"
    assert main(["replan", "--pipeline", "ra", "--instruction", "x", "--plan", "done()", "--cache-mode", "off",
                 "--cache-dir", str(tmp_path / "none2"), "--hints", str(hints)]) in (0, 1)
    assert not (tmp_path / "none").exists() and not (tmp_path / "none2").exists()


def test_cache_export_to_a_directory_leaves_no_stray_file(tmp_path: Path, capsys) -> None:
    folder = tmp_path / "cassettes"
    folder.mkdir()
    assert main(["cache", "export", str(folder), "--cache-dir", str(tmp_path / "cache")]) == 2
    assert "is a directory" in one_error_line(capsys)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cassettes"]
    assert list(folder.iterdir()) == []


@pytest.mark.parametrize(
    ("content", "problem"),
    [
        ("latin1".encode() + b"\xe9\xe9\n", "not UTF-8"),
        (("[" * 10_000 + "]" * 10_000 + "\n").encode(), "nested too deeply"),
    ],
    ids=["not-utf8", "nested-10k"],
)
def test_bad_cassettes(tmp_path: Path, capsys, content: bytes, problem: str) -> None:
    cassette = tmp_path / "bad.cassette.jsonl"
    cassette.write_bytes(content)
    assert main(["cache", "import", str(cassette), "--cache-dir", str(tmp_path / "cache")]) == 2
    line = one_error_line(capsys)
    assert problem in line and "bad.cassette.jsonl" in line


def test_a_full_disk_is_a_clear_error_and_the_run_resumes(tmp_path: Path) -> None:
    """RLIMIT_FSIZE makes every write past 12 kB fail as a full disk would (clean frames, under
    9 kB, still fit: the episode log is what fills up; noisy frames would not compress so far)."""
    out = tmp_path / "run"
    limited = ("import resource, signal\nsignal.signal(signal.SIGXFSZ, signal.SIG_IGN)\n"
               "resource.setrlimit(resource.RLIMIT_FSIZE, (12_000, 12_000))")
    done = run_cli(*ORACLE_RUN[:-3], "--tasks", "1,2", "--runs", "4", "--no-progress", "--out", str(out),
                   "--env-opt", "render_noise=0", cwd=tmp_path, preamble=limited)
    assert done.returncode == 2, done.stderr[-2000:]
    last = done.stderr.strip().splitlines()[-1]
    assert "file size limit" in last and "--resume" in last and "Traceback" not in done.stderr
    lines = (out / "episodes.jsonl").read_bytes()
    assert lines.endswith(b"\n") and len(lines.splitlines()) < 8  # some episodes kept, whole lines only
    assert not list(out.rglob("*.tmp"))
    resumed = run_cli(*ORACLE_RUN[:-3], "--tasks", "1,2", "--runs", "4", "--no-progress", "--out", str(out),
                      "--env-opt", "render_noise=0", "--resume", cwd=tmp_path)
    assert resumed.returncode == 0, resumed.stderr[-2000:]
    records = [json.loads(line) for line in (out / "episodes.jsonl").read_text().splitlines()]
    assert sorted((r["task"], r["run"]) for r in records) == [(t, r) for t in (1, 2) for r in range(4)]


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() != 0, reason="drops to an unprivileged user")
def test_a_read_only_out_folder(tmp_path: Path) -> None:
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o555)
    tmp_path.chmod(0o755)
    # everything the refusal needs is imported first, by one run as root into a folder it may write:
    # the checkout and the interpreter's files may be private to root (a CI checkout in a 0700 folder)
    warm = [*ORACLE_RUN, "--out", str(tmp_path / "warm"), "--cache-mode", "off"]
    drop = (f"import os\nfrom lera_flow.cli import main as warm_up\nassert warm_up({warm!r}) == 0\n"
            "os.setgid(65534)\nos.setuid(65534)")
    done = run_cli(*ORACLE_RUN, "--out", str(locked / "run"), "--cache-mode", "off", cwd=tmp_path, preamble=drop)
    assert done.returncode == 2, done.stderr[-2000:]
    last = done.stderr.strip().splitlines()[-1]
    assert "read-only or not permitted" in last and str(locked) in last and "Traceback" not in done.stderr


def test_write_atomic_leaves_nothing_on_failure_and_sweeps_leftovers(tmp_path: Path) -> None:
    target = tmp_path / "folder"
    target.mkdir()
    with pytest.raises(StorageError, match="is a directory"):
        write_atomic(target, "x")
    (tmp_path / ".run.json.abc.tmp").write_text("half")
    (tmp_path / "frames").mkdir()
    (tmp_path / "frames" / ".f.png.1.tmp").write_bytes(b"half")
    (tmp_path / "keep.tmp").write_text("not ours: no leading dot")
    assert remove_stale_temporaries(tmp_path) == 2
    assert (tmp_path / "keep.tmp").exists()
