"""The committed regression recordings: which pipeline, model and scenarios each cassette holds.

One ``Recording`` per cassette under ``tests/cassettes/``; the recorder
(``record.py``) and the replay tests read this table, so adding a row here is
all it takes to cover another pipeline or model.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

CASSETTE_DIR = Path(__file__).resolve().parent.parent / "cassettes"

SIM_MODEL = "openai/sim-vlm"
"""litellm model string of the simulated VLM behind the fake OpenAI-compatible server."""

FAKE_API_KEY = "sk-lera-flow-cassette-FAKE-KEY-4b1d9e"
"""Set as OPENAI_API_KEY while recording; tests check its bytes appear in no committed file."""

OFFLINE_API_BASE = "http://127.0.0.1:9/v1"
"""An api_base where nothing listens (a replay at another address than the recording's misses)."""


def recorded_api_base(cassette: Path) -> str:
    """The api_base a cassette was recorded at (part of every call's identity): a replay gives
    the same one; the server is gone by then, and a replay never connects anyway."""
    import json

    with cassette.open(encoding="utf-8") as handle:
        handle.readline()  # the header
        first = json.loads(handle.readline())
    return str(first["value"]["identity"]["address"].get("api_base", OFFLINE_API_BASE))  # reference: none

TASKS = "1,2,3,4,5,6,7,8,9,10"
RUNS = 2


@dataclass(frozen=True)
class Recording:
    """One cassette: a pipeline and a model over the fixed scenario subset."""

    name: str
    pipeline: str
    model: str
    tasks: str = TASKS
    runs: int = RUNS

    @property
    def cassette(self) -> Path:
        return CASSETTE_DIR / f"{self.name}.cassette.jsonl"

    @property
    def expected_episodes(self) -> Path:
        return CASSETTE_DIR / f"{self.name}.episodes.expected.jsonl"

    @property
    def expected_summary(self) -> Path:
        return CASSETTE_DIR / f"{self.name}.summary.expected.json"

    @property
    def needs_server(self) -> bool:
        return self.model == SIM_MODEL

    def run_args(self, *, mode: str, cache_dir: Path, out: Path, api_base: str, jobs: int = 1,
                 search_path: tuple[str, ...] = ()) -> list[str]:
        """``lera-flow`` arguments that run this recording's scenarios."""
        args = [
            "run", "--env", "tabletop", "--pipeline", self.pipeline, "--model", self.model,
            "--tasks", self.tasks, "--runs", str(self.runs), "--cache-mode", mode,
            "--cache-dir", str(cache_dir), "--out", str(out), "--jobs", str(jobs), "--no-progress",
        ]
        if self.needs_server:
            args += ["--api-base", api_base]
        for path in search_path:
            args += ["--search-path", path]
        return args


RECORDINGS: tuple[Recording, ...] = (
    *(Recording(f"{p}-sim-vlm", p, SIM_MODEL) for p in ("lera", "lra", "era", "ra", "baseline")),
    Recording("lera-reference", "lera", "reference"),
)


def recording(name: str) -> Recording:
    for rec in RECORDINGS:
        if rec.name == name:
            return rec
    raise KeyError(f"no recording {name!r} (known: {', '.join(r.name for r in RECORDINGS)})")
