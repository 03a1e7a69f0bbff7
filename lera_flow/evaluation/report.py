"""The run's ``report.html``: one self-contained page (no network, images inline).

Summary table, a per-task SR bar chart (inline SVG), and for each failed or
replanned episode the frames at each replan, every stage's prompt and output
(collapsible) and a diff of the old vs new plan. Rendered with Jinja2,
autoescaped; the data comes from the run's records and summary only.
"""

from __future__ import annotations

import base64
import difflib
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

from lera_flow.action_schemas.plan import Plan
from lera_flow.agent.records import EpisodeRecord
from lera_flow.atomic_files import write_atomic
from lera_flow.evaluation.summary import RowSummary, RunSummary, agent_label, model_label
from lera_flow.evaluation.writers import SREP_LINE, SREP_NOTE, fmt_cost, fmt_estimate, fmt_rate, fmt_tokens, fmt_value

REPORT_FILE = "report.html"
FRAMES_DIR = "frames"
PALETTE = ("#4e79a7", "#f28e2b", "#59a14f", "#e15759", "#76b7b2", "#edc948", "#b07aa1", "#9c755f")


@dataclass(frozen=True)
class Bar:
    x: float
    y: float
    width: float
    height: float
    color: str
    title: str


@dataclass(frozen=True)
class Tick:
    """A task label under its group of bars; long labels are shortened and turned."""

    x: float
    label: str
    title: str
    """The full label (shown on hover)."""


@dataclass(frozen=True)
class Chart:
    width: int
    height: int
    plot_top: int
    plot_bottom: int
    left: int
    bars: list[Bar]
    ticks: list[Tick]
    """One label under each group."""
    gridlines: list[tuple[float, str]]
    """(y, percent label)."""
    legend: list[tuple[str, str]]
    """(color, row label)."""
    label_angle: int = 0
    """Degrees the task labels are turned by (0 when they fit side by side)."""
    caption_y: float = 0.0
    """Where the axis caption ("task") goes, below the labels."""


CHAR_WIDTH = 6.6
"""Approximate width in px of one character of the 12 px label font."""
MAX_LABEL_CHARS = 28
LABEL_ANGLE = 40


def _shorten(label: str) -> str:
    return label if len(label) <= MAX_LABEL_CHARS else label[: MAX_LABEL_CHARS - 1] + "…"


def task_chart(summary: RunSummary) -> Chart:
    """Grouped SR bars per task; labels that would overlap their neighbours are turned by
    ``LABEL_ANGLE`` degrees and the chart grows to hold them."""
    import math

    rows = [r for r in summary.rows if r.episodes]
    tasks = list(dict.fromkeys(t.task for r in rows for t in r.tasks))  # summary order
    left, top, plot_h = 48, 16, 220
    group_w = max(24.0, 14.0 * max(1, len(rows)) + 10.0)
    labels = [_shorten(str(t)) for t in tasks]
    longest = max((len(label) for label in labels), default=0) * CHAR_WIDTH
    angle = 0 if longest <= group_w - 4 else LABEL_ANGLE
    rad = math.radians(angle)
    label_h = 16.0 if not angle else longest * math.sin(rad) + 12.0 * math.cos(rad) + 6.0
    spill = 0.0 if not angle else max(0.0, longest * math.cos(rad) - left)  # the first label reaches left
    left = int(left + spill)
    width = int(left + group_w * max(1, len(tasks)) + 16)
    bars: list[Bar] = []
    bar_w = (group_w - 10.0) / max(1, len(rows))
    for gi, task in enumerate(tasks):
        for ri, row in enumerate(rows):
            metrics = next((t.metrics for t in row.tasks if t.task == task), None)
            value = metrics.SR.value if metrics is not None and metrics.SR.value is not None else 0.0
            h = plot_h * value / 100.0
            bars.append(Bar(
                x=left + gi * group_w + 5.0 + ri * bar_w, y=top + plot_h - h, width=bar_w - 1.0,
                height=h, color=PALETTE[ri % len(PALETTE)],
                title=f"task {task}, {row.agent_label} / {row.model_label}: SR {value:.0f}%",
            ))
    plot_bottom = top + plot_h
    return Chart(
        width=max(width, 320), height=int(plot_bottom + label_h + 24), plot_top=top, plot_bottom=plot_bottom,
        left=left, bars=bars,
        ticks=[Tick(left + gi * group_w + group_w / 2, label, str(t)) for gi, (t, label) in enumerate(zip(tasks, labels))],
        gridlines=[(top + plot_h * (1 - p / 100), f"{p}%") for p in (0, 25, 50, 75, 100)],
        legend=[(PALETTE[i % len(PALETTE)], f"{r.agent_label} / {r.model_label}") for i, r in enumerate(rows)],
        label_angle=angle,
        caption_y=plot_bottom + label_h + 14,
    )


def plan_diff(old: Plan, new: Plan | None) -> list[tuple[str, str]]:
    """(kind, action) lines: kind is ``same``, ``removed`` or ``added``."""
    if new is None:
        return [("removed", str(a)) for a in old]
    lines: list[tuple[str, str]] = []
    for line in difflib.ndiff([str(a) for a in old], [str(a) for a in new]):
        tag, text = line[:2], line[2:]
        if tag == "  ":
            lines.append(("same", text))
        elif tag == "- ":
            lines.append(("removed", text))
        elif tag == "+ ":
            lines.append(("added", text))
    return lines


@dataclass(frozen=True)
class FrameRef:
    """A frame as the page shows it: a CSS class holding the image, and its size."""

    css_class: str
    width: int
    height: int


class FrameLoader:
    """Frames by sha256, each read once from the run's frames/ folder and stored once in the
    page (as a CSS class that every element showing it uses), however often it is shown."""

    def __init__(self, run_dir: Path) -> None:
        self.directory = run_dir / FRAMES_DIR
        self._refs: dict[str, FrameRef | None] = {}
        self._urls: dict[str, str] = {}

    def __call__(self, sha: str | None) -> FrameRef | None:
        if not sha:
            return None
        if sha not in self._refs:
            path = self.directory / f"{sha}.png"
            data = path.read_bytes() if path.is_file() else b""
            if data[:8] != b"\x89PNG\r\n\x1a\n" or len(data) < 24:
                self._refs[sha] = None
            else:
                width, height = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
                ref = FrameRef(css_class=f"frame-{sha[:16]}", width=width, height=height)
                self._refs[sha] = ref
                self._urls[ref.css_class] = "data:image/png;base64," + base64.b64encode(data).decode("ascii")
        return self._refs[sha]

    def stylesheet(self) -> str:
        """One rule per frame shown: ``.frame-<sha> { background-image: url(data:...) }``."""
        return "\n".join(f".{name} {{ background-image: url({url}); }}" for name, url in self._urls.items())


def episode_anchor(record: EpisodeRecord) -> str:
    safe = "".join(c if c.isalnum() else "-" for c in f"{record.pipeline}-{record.model}")
    return f"ep-{safe}-t{record.task}-r{record.run}"


def episode_title(record: EpisodeRecord, rows: Sequence[RowSummary] = ()) -> str:
    """``lera / openai/gpt-4o`` for a replanner, named as its Table-I row names it; the Oracle
    has no model."""
    row = next((r for r in rows if r.pipeline == record.pipeline and r.model == record.model), None)
    agent = row.agent_label if row is not None else agent_label(record.pipeline)
    if record.pipeline == "none":
        return agent
    return f"{agent} / {row.model_label if row is not None else model_label(record.model)}"


def render_report(
    run_dir: str | os.PathLike[str],
    summary: RunSummary,
    records: Sequence[EpisodeRecord],
    *,
    max_episodes: int = 400,
) -> Path:
    """Write ``report.html`` into ``run_dir`` and return its path."""
    from jinja2 import Environment, FileSystemLoader, select_autoescape

    root = Path(run_dir)
    # replanned episodes first (they carry frames, prompts and diffs), then the rest
    shown = [r for r in records if r.replans] + [r for r in records if not r.success and not r.replans]
    env = Environment(
        loader=FileSystemLoader(Path(__file__).with_name("templates")),
        autoescape=select_autoescape(("html", "j2"), default=True),
        trim_blocks=True,
        lstrip_blocks=True,
    )
    env.filters.update(estimate=fmt_estimate, value=fmt_value, cost=fmt_cost,
                       tokens=fmt_tokens, rate=fmt_rate)
    frames = FrameLoader(root)
    html = env.get_template("report.html.j2").render(
        summary=summary,
        chart=task_chart(summary),
        episodes=shown[:max_episodes],
        hidden=max(0, len(shown) - max_episodes),
        frame=frames,
        plan_diff=plan_diff,
        anchor=episode_anchor,
        episode_title=lambda record: episode_title(record, summary.rows),
        srep_note=SREP_NOTE,
        srep_line=SREP_LINE,
    )
    path = root / REPORT_FILE
    write_atomic(path, html)
    return path
