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
from datetime import datetime

from lera_flow.errors import UsageError


SHORTHAND_AGENT_FLAGS = {"checker_flip_p": "--checker-flip-p", "max_replans": "--max-replans",
                         "save_frames": "--save-frames"}


def env_options_from_args(args: argparse.Namespace):  # type: ignore[no-untyped-def]
    """The ``--env-opt`` values validated by the environment's options model."""
    from lera_flow.envs import get_entry
    from lera_flow.options import parse_assignments

    entry = get_entry(args.env)
    return parse_assignments(getattr(args, "env_options", []), entry.options, flag="--env-opt",
                             owner=f"environment {entry.name!r}")


def agent_options_from_args(args: argparse.Namespace):  # type: ignore[no-untyped-def]
    """``AgentOptions`` from ``--agent-opt`` and the shorthand flags (given twice is an error)."""
    from lera_flow.agent.options import AgentOptions
    from lera_flow.options import parse_assignments

    base: dict[str, object] = {}
    labels: dict[str, str] = {}
    for field, flag in SHORTHAND_AGENT_FLAGS.items():
        value = getattr(args, field, None)
        if value is not None:
            base[field] = value
            labels[field] = flag if value is True else f"{flag} {value}"
    return parse_assignments(getattr(args, "agent_options", []), AgentOptions, flag="--agent-opt",
                             owner="the agent", base=base, base_labels=labels)


def request_from_args(args: argparse.Namespace):  # type: ignore[no-untyped-def]
    from lera_flow.envs import runs_per_task
    from lera_flow.evaluation.harness import RunRequest
    from lera_flow.router.settings import RouterSettings

    router = RouterSettings.from_args(args).model_dump(mode="json", exclude={"model"})
    router = {k: v for k, v in router.items() if v is not None}
    out = args.out or f"runs/{datetime.now().strftime('%Y%m%d-%H%M%S')}"
    if args.jobs < 1:
        raise UsageError(f"--jobs must be at least 1 (got {args.jobs})")
    return RunRequest(
        env=args.env,
        env_options=env_options_from_args(args).model_dump(mode="json"),
        agent=agent_options_from_args(args),
        pipelines=list(args.pipeline),
        models=list(args.model),
        tasks=args.tasks,
        runs=args.runs if args.runs is not None else runs_per_task(args.env),
        jobs=args.jobs,
        out=out,
        resume=args.resume,
        overrides=list(args.overrides),
        search_path=list(args.search_path),
        router=router,
        progress=not args.no_progress,
    )


def main(args: argparse.Namespace) -> int:
    from lera_flow.evaluation.harness import execute_run
    from lera_flow.evaluation.writers import table_one

    request = request_from_args(args)
    try:
        outcome = execute_run(request)
    except KeyboardInterrupt:
        print(
            f"lera-flow run: interrupted; finished episodes are in {request.out}/episodes.jsonl. "
            f"Continue with the same command plus --resume.",
            file=sys.stderr,
        )
        raise
    summary = outcome.summary
    print(table_one(summary))
    print()
    print(
        f"{summary.episodes}/{summary.expected_episodes} episodes "
        f"({outcome.new_episodes} run now) in {summary.elapsed_s or 0.0:.1f} s; "
        f"summaries: {outcome.run_dir}/summary.md"
    )
    failures = outcome.infrastructure_failures
    if failures:
        print(f"{failures} episodes ended in provider errors, environment errors or a spent budget "
              "(exit code 1)")
    print(f"report: {outcome.report}")
    return 1 if failures else 0
