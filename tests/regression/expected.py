"""Expected results of a replay: episode records and the summary without wall-clock fields.

``normalize`` drops the fields that measure time (latencies, wall times,
creation stamps) and replaces each stage's rendered prompt text by its sha256
(the prompt itself is already pinned by ``messages_sha256``; the hash keeps the
committed files small). ``first_difference`` names the first path where two
normalized values differ, so a failing replay says what changed.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

VOLATILE_KEYS = frozenset({
    "latency_s", "recorded_latency_s", "wall_time_s", "elapsed_s", "created_at", "episode_time_mean_s",
    "episode_time_p95_s",
})
"""Clock readings: they differ on every run and are never compared."""

CACHE_KEYS = frozenset({"cache_hit", "cache_hits", "provider_calls", "provider_attempts"})
"""Differ between a recording run (misses) and a replay (hits); ignored only when comparing those two."""


def normalize(value: Any, *, ignore: frozenset[str] = frozenset()) -> Any:
    """``value`` (parsed JSON) without volatile fields and with prompt texts hashed."""
    if isinstance(value, dict):
        out: dict[str, Any] = {}
        for key, item in value.items():
            if key in VOLATILE_KEYS or key in ignore:
                continue
            if key == "prompt_text" and isinstance(item, str):
                out["prompt_text_sha256"] = hashlib.sha256(item.encode()).hexdigest()
                continue
            out[key] = normalize(item, ignore=ignore)
        return out
    if isinstance(value, list):
        return [normalize(item, ignore=ignore) for item in value]
    return value


def episode_key(record: dict[str, Any]) -> tuple[str, str, int, int]:
    return (record["pipeline"], record["model"], record["task"], record["run"])


def run_episodes(run_dir: Path, *, ignore: frozenset[str] = frozenset()) -> list[dict[str, Any]]:
    """A run directory's episodes, normalized and sorted by (pipeline, model, task, run)."""
    lines = (run_dir / "episodes.jsonl").read_text(encoding="utf-8").splitlines()
    records = [normalize(json.loads(line), ignore=ignore) for line in lines if line.strip()]
    return sorted(records, key=episode_key)


def run_summary(run_dir: Path, *, ignore: frozenset[str] = frozenset()) -> dict[str, Any]:
    summary = json.loads((run_dir / "summary.json").read_text(encoding="utf-8"))
    summary.pop("run", None)  # the run directory's name
    return normalize(summary, ignore=ignore)


def dump_episodes(records: list[dict[str, Any]]) -> str:
    return "".join(json.dumps(r, sort_keys=True, ensure_ascii=False) + "\n" for r in records)


def dump_summary(summary: dict[str, Any]) -> str:
    return json.dumps(summary, sort_keys=True, indent=1, ensure_ascii=False) + "\n"


def load_episodes(path: Path) -> list[dict[str, Any]]:
    return [json.loads(line) for line in path.read_text(encoding="utf-8").splitlines() if line.strip()]


def load_summary(path: Path) -> dict[str, Any]:
    return json.loads(path.read_text(encoding="utf-8"))


def first_difference(expected: Any, actual: Any, path: str = "") -> str | None:
    """``None`` when equal, else ``path: expected ... got ...`` for the first difference."""
    if isinstance(expected, dict) and isinstance(actual, dict):
        for key in sorted(set(expected) | set(actual)):
            if key not in actual:
                return f"{path}.{key}: missing (expected {_short(expected[key])})"
            if key not in expected:
                return f"{path}.{key}: unexpected field ({_short(actual[key])})"
            found = first_difference(expected[key], actual[key], f"{path}.{key}")
            if found:
                return found
        return None
    if isinstance(expected, list) and isinstance(actual, list):
        for i, (e, a) in enumerate(zip(expected, actual)):
            found = first_difference(e, a, f"{path}[{i}]")
            if found:
                return found
        if len(expected) != len(actual):
            return f"{path}: expected {len(expected)} items, got {len(actual)}"
        return None
    if expected != actual:
        return f"{path}: expected {_short(expected)}, got {_short(actual)}"
    return None


def _short(value: Any) -> str:
    text = json.dumps(value, ensure_ascii=False)
    return text if len(text) <= 200 else text[:197] + "..."
