"""``lera-flow compare``: side-by-side rows, differences and interval overlap."""

from __future__ import annotations

from lera_flow.cli import main

from tests.evaluation import fake_world


def test_compare_two_runs(tmp_path, monkeypatch, capsys) -> None:
    fake_world.install(monkeypatch)
    base = ["--env", "fake", "--jobs", "1", "--model", "reference", "--runs", "6", "--cache-mode", "off", "--no-progress"]
    assert main(["run", "--pipeline", "none", "good", "--out", str(tmp_path / "A"), *base]) == 0
    assert main(["run", "--pipeline", "none", "bad", "--out", str(tmp_path / "B"), *base]) == 0
    capsys.readouterr()
    assert main(["compare", str(tmp_path / "A"), str(tmp_path / "B")]) == 0
    out = capsys.readouterr().out
    lines = [l for l in out.splitlines() if l.startswith("| ")]
    assert "| A | B |" in lines[0] and "overlap" in lines[0]
    oracle_sr = next(l for l in lines if l.startswith("| Oracle") and "| SR |" in l)
    assert "+0.00" in oracle_sr and oracle_sr.rstrip().endswith("yes |")
    good_sr = next(l for l in lines if l.startswith("| good") and "| SR |" in l)
    assert good_sr.count(" - ") >= 1  # 'good' is missing from run B
    assert main(["compare", str(tmp_path / "A")]) == 2
    assert main(["compare", str(tmp_path / "A"), str(tmp_path / "nope")]) == 2


def test_compare_warns_on_every_mismatch_and_refuses_other_environments(tmp_path, monkeypatch, capsys) -> None:
    import json

    fake_world.install(monkeypatch)
    common = ["--model", "reference", "--cache-mode", "off", "--no-progress", "--pipeline", "none", "--jobs", "1"]
    assert main(["run", "--env", "fake", "--runs", "6", "--out", str(tmp_path / "A"), *common]) == 0
    assert main(["run", "--env", "fake", "--runs", "3", "--out", str(tmp_path / "B"), *common]) == 0
    assert main(["run", "--env", "tabletop", "--tasks", "1", "--runs", "1", "--out", str(tmp_path / "T"),
                 *common]) == 0
    capsys.readouterr()
    assert main(["compare", str(tmp_path / "A"), str(tmp_path / "B")]) == 0
    err = capsys.readouterr().err
    assert "runs per task differ" in err and "episode counts differ" in err
    assert main(["compare", str(tmp_path / "A"), str(tmp_path / "T")]) == 2
    assert "different environments" in capsys.readouterr().err
    assert main(["compare", str(tmp_path / "A"), str(tmp_path / "T"), "--force", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert any("environment differ" in w for w in data["warnings"])
    assert {r["metric"] for r in data["rows"]} == {"SR", "GCR", "SRep", "SRep_attempts"}
