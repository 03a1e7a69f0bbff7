"""``lera-flow run``: benchmark pipelines x models over an environment's scenarios.

Writes ``runs/NAME/`` (run.json, episodes.jsonl, summaries, report.html), prints
the Table-I summary and the report path. Exit codes: 0 when the run completed,
even if episodes failed (goal not reached, invalid plans, the replan limit are
results); 1 when episodes ended in ``provider_error``, ``budget_exceeded`` or
``env_error`` (the run had infrastructure failures to report; ``--resume`` runs
the ``env_error`` episodes again); 2 for usage/config errors;
130 after Ctrl-C (the directory stays resumable with ``--resume``).
"""

from __future__ import annotations

import argparse
import sys



SHORTHAND_AGENT_FLAGS = {"checker_flip_p": "--checker-flip-p", "max_replans": "--max-replans",
                         "save_frames": "--save-frames"}


def agent_options_from_args(args: argparse.Namespace):  # type: ignore[no-untyped-def]
    """``AgentOptions`` from ``--agent-opt`` and the shorthand flags (given twice is an error)."""
    from lera_flow.agent.options import AgentOptions
    from lera_flow.option_assignments import parse_assignments

    base: dict[str, object] = {}
    labels: dict[str, str] = {}
    for field, flag in SHORTHAND_AGENT_FLAGS.items():
        value = vars(args)[field]
        if value is not None:
            base[field] = value
            labels[field] = flag if value is True else f"{flag} {value}"
    return parse_assignments(args.agent_options, AgentOptions, flag="--agent-opt",
                             owner="the agent", base=base, base_labels=labels)


def spec_from_args(args: argparse.Namespace):  # type: ignore[no-untyped-def]
    """The ``RunSpec`` of a ``lera-flow run`` command line; a flag left out keeps the
    field's default (the one place defaults live)."""
    from lera_flow.envs import get_entry
    from lera_flow.evaluation.run_spec import RunSpec
    from lera_flow.option_assignments import validate_flags
    from lera_flow.router.settings import RouterSettings

    given = {
        "env": args.env,
        "env_options": get_entry(args.env).options_from(args.env_options),
        "agent": agent_options_from_args(args),
        "router": RouterSettings.from_args(args),
        "pipelines": list(args.pipeline),
        "models": list(args.model),
        "tasks": args.tasks,
        "runs": args.runs,
        "jobs": args.jobs,
        "executor": args.executor,
        "ray_address": args.ray_address,
        "out": args.out,
        "resume": args.resume,
        "overrides": list(args.overrides),
        "search_path": list(args.search_path),
        "progress": not args.no_progress,
    }
    flags = {"runs": "--runs", "jobs": "--jobs", "executor": "--executor", "pipelines": "--pipeline",
             "models": "--model", "tasks": "--tasks"}
    return validate_flags({k: v for k, v in given.items() if v is not None}, RunSpec, flags)


def main(args: argparse.Namespace) -> int:
    from lera_flow.evaluation.harness import default_out, execute_run
    from lera_flow.evaluation.writers import SREP_LINE, SREP_NOTE, missing_text, table_one

    spec = spec_from_args(args)
    spec = spec.model_copy(update={"out": spec.out or default_out()})
    try:
        outcome = execute_run(spec)
    except KeyboardInterrupt:
        print(
            f"lera-flow run: interrupted; finished episodes are in {spec.out}/episodes.jsonl "
            "(the summaries say INCOMPLETE). Continue with the same command plus --resume.",
            file=sys.stderr,
        )
        raise
    from lera_flow.evaluation.causes import failure_causes, no_answer_sentence, no_answers, plural
    from lera_flow.evaluation.harness import INFRASTRUCTURE_FAILURES

    summary = outcome.summary
    failures = outcome.infrastructure_failures
    causes = failure_causes(outcome.records, INFRASTRUCTURE_FAILURES)
    unanswered = no_answers(outcome.records)
    if args.json:
        import json

        payload = {"run_dir": str(outcome.run_dir), "report": str(outcome.report),
                   "new_episodes": outcome.new_episodes, "model_calls": summary.calls_line,
                   "summary": json.loads(summary.model_dump_json()),
                   "failure_causes": [{"episodes": n, "cause": cause} for n, cause in causes],
                   "no_answers": unanswered}
        print(json.dumps(payload, indent=2))
        return 1 if failures else 0
    print(table_one(summary, cost=True))
    print(SREP_LINE)
    print()
    print(SREP_NOTE)
    print()
    print(
        f"{summary.episodes}/{summary.expected_episodes} episodes counted "
        f"({outcome.new_episodes} run now) in {summary.elapsed_s or 0.0:.1f} s; "
        f"summaries: {outcome.run_dir}/summary.md"
    )
    print(summary.calls_line)
    if unanswered:
        print(no_answer_sentence(unanswered) + " (each ends its replan; see summary.md)")
    if not summary.complete:
        print(f"INCOMPLETE: {missing_text(summary)}")
    if failures:
        print(f"{plural(failures, 'episode')} ended in provider errors, environment errors or a spent "
              "budget, not counted in the table (exit code 1):")
        for count, cause in causes:
            print(f"  {count} × {cause}")
    print(f"report: {outcome.report}")
    return 1 if failures else 0
