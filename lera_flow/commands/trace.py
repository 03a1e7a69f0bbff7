"""``lera-flow trace RUN --task T --run R``: one episode of a run, step by step, in the terminal.

Reads ``episodes.jsonl`` only: the steps with the true outcome beside the
checker's verdict, each replan with the plan before and after, and every
stage's prompt (abridged) and answer. What a model wrote is printed with its
control and bidi characters escaped (``lera_flow.terminal``); ``--json`` escapes them too.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from lera_flow.agent.records import EpisodeRecord
from lera_flow.errors import UsageError
from lera_flow.evaluation.episode_log import EpisodeStore
from lera_flow.terminal import printable

PROMPT_LINES = 12
"""Lines of each stage prompt shown (the record holds it whole; --json prints it)."""


def find_episode(run_dir: str, task: int, run: int, pipeline: str | None, model: str | None) -> EpisodeRecord:
    """The record of (pipeline, model, task, run) in ``run_dir``; ambiguity and absence are errors."""
    folder = Path(run_dir)
    if not (folder / "episodes.jsonl").is_file():
        raise UsageError(f"{run_dir}: no episodes.jsonl (is it a lera-flow run directory?)")
    records = [r for r in EpisodeStore(folder).load() if r.task == task and r.run == run]
    if pipeline is not None:
        records = [r for r in records if r.pipeline == pipeline]
    if model is not None:
        records = [r for r in records if r.model == model]
    if not records:
        raise UsageError(f"{run_dir}: no episode for task {task}, run {run}"
                         + (f", pipeline {pipeline}" if pipeline else "") + (f", model {model}" if model else ""))
    if pipeline is None and len({r.pipeline for r in records}) > 1:
        records = [r for r in records if r.pipeline != "none"] or records
    if len(records) > 1 and (pipeline is None or model is None):
        choices = ", ".join(f"--pipeline {r.pipeline} --model {r.model}" for r in records)
        raise UsageError(f"{run_dir}: task {task} run {run} has {len(records)} episodes; choose one: {choices}")
    return records[0]


def _abridged(text: str, limit: int = PROMPT_LINES) -> list[str]:
    lines = text.replace("\r\n", "\n").split("\n")  # a lone CR or other separator is escaped, not a line break
    shown = lines[:limit]
    if len(lines) > limit:
        shown.append(f"... ({len(lines) - limit} more lines; --json prints all)")
    return shown


def render(record: EpisodeRecord) -> str:
    verdict = "success" if record.success else f"failed ({record.failure})"
    out = [
        f"{record.pipeline} @ {record.model}, task {record.task} run {record.run} (seed {record.seed}): {verdict}",
        f"instruction: {record.instruction}",
        f"goals: {record.goals_satisfied}/{record.goals_total} satisfied; ended by {record.end_reason}"
        + (f": {record.failure_message}" if record.failure_message else ""),
        "",
    ]
    replans = {r.step: r for r in record.replans}
    for step in record.steps:
        checker = "ok" if step.checker_success else "FAILED"
        truth = "" if step.checker_success == step.true_success else (
            f" (truly {'ok' if step.true_success else 'failed'})")
        note = f"  {step.message}" if step.message else ""
        out.append(f"{step.index:>3}. [plan {step.plan_index}] {step.action}  checker: {checker}{truth}{note}")
        replan = replans.get(step.index)
        if replan is None:
            continue
        out.append(f"     replan {replan.index} ({replan.latency_s:.2f} s): old plan {replan.old_plan}")
        for stage in replan.result.stages:
            hit = ", cache hit" if stage.cache_hit else ""
            out.append(f"       stage {stage.stage} ({stage.model}, {stage.attempts} attempt(s){hit})")
            out += [f"         > {line}" for line in _abridged(stage.prompt_text)]
            out += [f"         < {line}" for line in _abridged(stage.raw_output, 40)]
            out += [f"         ! parse error: {error}" for error in stage.parse_errors]
        new = replan.new_plan if replan.new_plan is not None else f"none ({replan.result.failure.kind})" \
            if replan.result.failure else "none"
        out.append(f"     new plan: {new}")
    goals = "; ".join(f"{'+' if g.satisfied else '-'} {g.goal}" for g in record.goals)
    out += ["", f"goals: {goals}"]
    return "\n".join(out)


def main(args: argparse.Namespace) -> int:
    record = find_episode(args.run_dir, args.task, args.run, args.pipeline, args.model)
    print(json.dumps(json.loads(record.model_dump_json()), indent=2) if args.json else printable(render(record)))
    return 0
