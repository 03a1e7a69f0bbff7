"""report.html: self-contained, one section per failed or replanned episode, real images."""

from __future__ import annotations

import base64
import hashlib
import io
import json
import re

from PIL import Image as PILImage

from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.evaluation.harness import execute_run
from lera_flow.evaluation.report import plan_diff

from tests.evaluation import fake_world


def test_report_sections_images_and_escaping(tmp_path, monkeypatch) -> None:
    fake_world.install(monkeypatch)
    out = tmp_path / "run"
    execute_run(fake_world.spec(out, pipelines=["none", "good", "bad"], runs=4))
    html = (out / "report.html").read_text()
    episodes = [json.loads(l) for l in (out / "episodes.jsonl").read_text().splitlines()]
    failed = [e for e in episodes if not e["success"]]
    replanned_ok = [e for e in episodes if e["success"] and e["replans"]]
    assert failed and replanned_ok
    assert html.count('<section class="episode failed"') == len(failed)
    assert html.count('<section class="episode succeeded"') == len(replanned_ok)
    for e in failed:
        assert f'id="ep-{e["pipeline"]}-{e["model"]}-t{e["task"]}-r{e["run"]}"' in html
    # every frame shown to a model is in the page once, decodes as the PNG that was hashed,
    # and each replan that showed it points at it
    stored = dict(re.findall(r"\.(frame-[0-9a-f]{16}) \{ background-image: url\(data:image/png;base64,"
                             r"([A-Za-z0-9+/=]+)\); \}", html))
    replan_frames = [r["frame_sha256"] for e in episodes for r in e["replans"] if r["frame_sha256"]]
    assert replan_frames and {f"frame-{sha[:16]}" for sha in replan_frames} <= set(stored)
    assert html.count("background-image: url(data:") == len(stored)  # each frame stored once
    for name, data in stored.items():
        png = base64.b64decode(data)
        PILImage.open(io.BytesIO(png)).verify()
        assert hashlib.sha256(png).hexdigest().startswith(name.removeprefix("frame-"))
    shown = re.findall(r'<div class="frame (frame-[0-9a-f]{16})" role="img" aria-label="frame at replan', html)
    assert sorted(shown) == sorted(f"frame-{sha[:16]}" for sha in replan_frames)
    # an Oracle failure shows the frame of the step reported failed
    oracle_failed = [e for e in episodes if e["pipeline"] == "none" and not e["success"]]
    assert oracle_failed and html.count('aria-label="frame when') == len(oracle_failed)
    # self-contained: no external fetches; model text is escaped, never markup
    assert not re.search(r'(src|href)="(https?:)?//', html)
    assert "<b>the scene</b>" not in html and "&lt;b&gt;the scene&lt;/b&gt;" in html
    assert "<details>" in html and "<svg" in html


def test_plan_diff_marks_added_and_removed_actions() -> None:
    old = Plan.of([Action.of("place", "red bowl"), Action.of("done")])
    new = Plan.of([Action.of("locate", "cyan block"), Action.of("pick", "cyan block"),
                   Action.of("place", "red bowl"), Action.of("done")])
    diff = plan_diff(old, new)
    assert [k for k, _ in diff] == ["added", "added", "same", "same"]
    assert plan_diff(old, None) == [("removed", "place('red bowl')"), ("removed", "done()")]


def _summary(task_names: list[str], rows: int = 2):  # type: ignore[no-untyped-def]
    from types import SimpleNamespace as NS

    def task(name: str, sr: float):  # type: ignore[no-untyped-def]
        return NS(task=name, metrics=NS(SR=NS(value=sr)))

    return NS(rows=[NS(episodes=10, agent_label=f"agent {r}", model_label="m",
                       tasks=[task(n, 50.0) for n in task_names]) for r in range(rows)])


def test_chart_labels_that_fit_stay_level() -> None:
    from lera_flow.evaluation.report import CHAR_WIDTH, task_chart

    chart = task_chart(_summary([str(i) for i in range(1, 11)]))
    assert chart.label_angle == 0
    gap = chart.ticks[1].x - chart.ticks[0].x
    assert all(len(t.label) * CHAR_WIDTH <= gap - 4 for t in chart.ticks)


def test_long_chart_labels_are_turned_shortened_and_given_room() -> None:
    import math

    from lera_flow.evaluation.report import CHAR_WIDTH, MAX_LABEL_CHARS, task_chart

    names = ["Wash dishes with dishwasher", "Put groceries in Fridge", "Go to toilet",
             "A category whose name is much longer than any real one"]
    chart = task_chart(_summary(names))
    level = task_chart(_summary(["1", "2", "3", "4"]))
    assert chart.label_angle > 0
    gap = chart.ticks[1].x - chart.ticks[0].x
    assert gap * math.sin(math.radians(chart.label_angle)) >= 12  # turned labels do not touch (12 px font)
    assert max(len(t.label) for t in chart.ticks) <= MAX_LABEL_CHARS and chart.ticks[3].label.endswith("…")
    assert chart.ticks[3].title == names[3]
    longest = max(len(t.label) for t in chart.ticks) * CHAR_WIDTH
    assert chart.caption_y >= chart.plot_bottom + longest * math.sin(math.radians(chart.label_angle))
    assert chart.height > level.height
    first_reach = chart.ticks[0].x - longest * math.cos(math.radians(chart.label_angle))
    assert first_reach >= 0  # the first label stays inside the picture


def test_report_frames_keep_their_aspect_ratio(tmp_path) -> None:
    from pathlib import Path

    from lera_flow.evaluation.report import FrameLoader

    wide = io.BytesIO()
    PILImage.new("RGB", (300, 120), (10, 20, 30)).save(wide, "PNG")
    sha = hashlib.sha256(wide.getvalue()).hexdigest()
    (tmp_path / "frames").mkdir()
    (tmp_path / "frames" / f"{sha}.png").write_bytes(wide.getvalue())
    loader = FrameLoader(tmp_path)
    ref = loader(sha)
    assert ref is not None and (ref.width, ref.height) == (300, 120) and loader(sha) is ref
    assert loader("0" * 64) is None  # a frame that was never written is simply not shown
    assert loader.stylesheet().count("background-image") == 1
    template = (Path(__file__).resolve().parents[2] / "lera_flow" / "evaluation" / "templates" / "report.html.j2").read_text()
    assert "aspect-ratio: {{ shown.width }} / {{ shown.height }}" in template
    assert re.search(r"\.frame \{[^}]*center / contain", template)  # scaled whole, never cropped


def test_episode_titles_name_the_oracle_without_a_model_and_the_reference_as_not_a_vlm() -> None:
    from types import SimpleNamespace as NS

    from lera_flow.evaluation.report import episode_title

    assert episode_title(NS(pipeline="none", model="reference")) == "Oracle (no replanning)"
    assert episode_title(NS(pipeline="lera", model="reference")) == "lera / reference (privileged, not a VLM)"
    assert episode_title(NS(pipeline="my/pipelines/x.yaml", model="openai/gpt-4o")) == "x.yaml / openai/gpt-4o"
