"""``lera-flow replan``: one replan from the command line (instruction, image, plan).

Prints the new plan in the Replan stage's format (or the whole result with
``--json``); exit 1 when no valid plan came back. ``--model reference`` reads
privileged state from ``--hints FILE`` and is refused without it (exit 2), as
the Python API and the service refuse it.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from lera_flow.defaults import FAILED_ACTION, FAILED_ACTION_FLAG
from lera_flow.errors import UsageError
from lera_flow.messages import ReferenceHints
from lera_flow.pipeline.api import split_actions

def load_hints(path: str) -> ReferenceHints:
    """``ReferenceHints`` from a YAML or JSON file with ``plan`` (list or text), ``facts``, ``failure``."""
    from lera_flow.errors import ConfigError
    from lera_flow.pipeline.api import as_hints
    from lera_flow.yaml_source import load_yaml_source

    source = Path(path)
    return as_hints(load_yaml_source(source, error=ConfigError).data, where=str(source))


def main(args: argparse.Namespace) -> int:
    from lera_flow.action_schemas.render import render_plan
    from lera_flow.pipeline.api import replan_result
    from lera_flow.router.build import build_router
    from lera_flow.router.model_ref import model_ref
    from lera_flow.router.settings import RouterSettings

    from lera_flow.router.preflight import check_run

    settings = RouterSettings.from_args(args)
    for model in check_run([args.model], settings, args.search_path):
        if settings.budget_usd is not None:  # a one-off call: the price only matters for a budget
            print(f"lera-flow replan: note: the cost of {model} is unknown", file=sys.stderr)
    failed = getattr(args, FAILED_ACTION)
    if failed < 1:
        raise UsageError(f"{FAILED_ACTION_FLAG} is 1-based: the first action is 1")
    hints: Any = load_hints(args.hints) if args.hints else None
    objects = [o.strip() for o in args.objects.split(",") if o.strip()] if args.objects else None
    plan_actions = split_actions(args.plan)
    if failed > len(plan_actions):
        raise UsageError(f"{FAILED_ACTION_FLAG} {failed}: the plan has only {len(plan_actions)} actions")
    failed_text = plan_actions[failed - 1]
    executed = args.executed if args.executed else ", ".join(plan_actions[: failed - 1])
    ref = model_ref(args.model)
    if ref.is_reference and hints is None:  # refused as the Python API and the service refuse it
        raise UsageError("--model reference replans from the environment's privileged state: give it as "
                         "--hints FILE (YAML or JSON with plan, facts, failure), or choose a real --model")
    from lera_flow.pipeline.loader import load_pipeline
    from lera_flow.router.vision import pipeline_vision

    pipeline = load_pipeline(args.pipeline, search_path=tuple(args.search_path), overrides=tuple(args.overrides),
                             default_model=args.model, action_schema=args.action_schema)
    for line in pipeline_vision(pipeline, settings.vision)[1]:  # before the call
        print(f"lera-flow replan: warning: {line}", file=sys.stderr)
    router = build_router(settings)
    try:
        result = replan_result(
            instruction=args.instruction,
            image=args.image,
            plan=args.plan,
            executed=executed,
            failed_action=failed_text,
            pipeline=pipeline,
            model=args.model,
            objects=objects,
            hints=hints,
            router=router,
        )
    finally:
        if router.cache is not None:
            router.cache.close()
    label = ref.label
    if args.json:
        payload = json.loads(result.model_dump_json())
        payload["model"] = label
        payload["plan_text"] = render_plan(result.plan) if result.plan is not None else None
        print(json.dumps(payload, indent=2))
    elif result.plan is not None:
        print(render_plan(result.plan))
    if result.failure is not None:
        print(
            f"lera-flow replan: no new plan ({result.failure.kind}): {result.failure.message}",
            file=sys.stderr,
        )
        return 1
    return 0
