"""Progress output: a bar on a TTY, quarter lines in logs, silence with --no-progress."""

from __future__ import annotations

import io

from tests.agent.runs import episode
from lera_flow.evaluation.progress import RunProgress

from tests.agent.fake_env import FakeEnv


def records(n: int):  # type: ignore[no-untyped-def]
    env = FakeEnv()
    return [episode(env, 1, r) for r in range(n)]


def test_log_lines_at_each_quarter_and_silence_when_disabled() -> None:
    recs = records(8)
    stream = io.StringIO()
    progress = RunProgress(8, 0, enabled=True, stream=stream)
    for rec in recs:
        progress.update(rec)
    lines = stream.getvalue().splitlines()
    assert [l.split(",")[0] for l in lines] == [f"lera-flow run: {k}/8 episodes" for k in (2, 4, 6, 8)]
    quiet = io.StringIO()
    off = RunProgress(8, 0, enabled=False, stream=quiet)
    for rec in recs:
        off.update(rec)
    assert quiet.getvalue() == ""


def test_progress_shows_sr_per_agent() -> None:
    recs = records(4)
    good = [r.model_copy(update={"pipeline": "lera", "success": True}) for r in recs]
    stream = io.StringIO()
    progress = RunProgress(8, 0, enabled=True, stream=stream)
    for rec in recs + good:
        progress.update(rec)
    last = stream.getvalue().splitlines()[-1]
    oracle = 100 * sum(r.success for r in recs) / len(recs)
    assert f"Oracle (no replanning) {oracle:.0f}%" in last and "lera 100%" in last
