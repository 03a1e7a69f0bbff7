"""report.html: self-contained, one section per failed or replanned episode, real images."""

from __future__ import annotations

import base64
import io
import json
import re

from PIL import Image as PILImage

from lera_flow.evaluation.harness import execute_run
from lera_flow.evaluation.report import plan_diff
from lera_flow.schemas.plan import Action, Plan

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
    # every frame shown to a model is inline and decodes as the PNG that was hashed
    urls = re.findall(r'src="data:image/png;base64,([A-Za-z0-9+/=]+)"', html)
    replan_frames = [r["frame_sha256"] for e in episodes for r in e["replans"] if r["frame_sha256"]]
    assert len(urls) == len(replan_frames) > 0
    for data in urls:
        img = PILImage.open(io.BytesIO(base64.b64decode(data)))
        img.verify()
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
