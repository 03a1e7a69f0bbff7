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
    assert "+0.00" in oracle_sr and "| yes | p=1 (first only 0, other only 0" in oracle_sr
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


def test_compare_two_models_lines_up_by_pipeline_with_a_paired_test(tmp_path, monkeypatch, capsys) -> None:
    import json

    from lera_flow.evaluation.runtime import Runtime

    fake_world.install(monkeypatch)
    replanner = Runtime.replanner

    def by_model(self, pipeline, model, *calls):  # type: ignore[no-untyped-def]
        # model "openai/weak" answers like the 'bad' pipeline: every replan an invalid plan
        return replanner(self, "bad" if model == "openai/weak" and pipeline != "none" else pipeline, model, *calls)

    monkeypatch.setattr(Runtime, "replanner", by_model)
    base = ["--env", "fake", "--jobs", "1", "--runs", "6", "--cache-mode", "off", "--no-progress",
            "--pipeline", "none", "good"]
    assert main(["run", "--model", "openai/strong", "--out", str(tmp_path / "strong"), *base]) == 0
    assert main(["run", "--model", "openai/weak", "--out", str(tmp_path / "weak"), *base]) == 0
    capsys.readouterr()
    assert main(["compare", str(tmp_path / "strong"), str(tmp_path / "weak"), "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["rows"]
    sr = next(r for r in rows if r["agent"] == "good" and r["metric"] == "SR")
    assert sr["model"].startswith("openai/strong") and " vs openai/weak" in sr["model"]
    assert None not in sr["estimates"]
    assert sr["deltas"][0] < 0
    (test,) = sr["paired"]
    strong = [json.loads(l) for l in (tmp_path / "strong" / "episodes.jsonl").read_text().splitlines()]
    weak = {(e["task"], e["run"]): e["success"] for e in
            map(json.loads, (tmp_path / "weak" / "episodes.jsonl").read_text().splitlines()) if e["pipeline"] == "good"}
    only_strong = sum(1 for e in strong if e["pipeline"] == "good" and e["success"] and not weak[(e["task"], e["run"])])
    assert test["only_a"] == only_strong >= 3 and test["only_b"] == 0 and test["p_value"] == 2 / 2 ** only_strong
    assert main(["compare", str(tmp_path / "strong"), str(tmp_path / "weak")]) == 0
    line = next(l for l in capsys.readouterr().out.splitlines() if l.startswith("| good") and "| SR |" in l)
    assert f"first only {only_strong}, other only 0" in line and " - " not in line


def test_the_exact_mcnemar_test() -> None:
    from lera_flow.evaluation.paired import mcnemar_exact, paired_sr

    assert mcnemar_exact(0, 0) == 1.0 and mcnemar_exact(5, 0) == 2 / 32 and mcnemar_exact(3, 3) == 1.0
    assert abs(mcnemar_exact(1, 9) - 0.021484375) < 1e-12
    assert paired_sr({(1, 0): True}, {(1, 1): True}) is None  # other episodes: no paired test
