"""``lera-flow show PIPELINE``: a pipeline's stages, wiring and models as readable text.

Loads the pipeline exactly as a run would (overrides and the run's default
model applied, every check done) and prints the stages in execution order.
"""

from __future__ import annotations

import argparse

from lera_flow.messages import Decoding
from lera_flow.pipeline.pipeline_spec import AGENT_INPUTS, Pipeline
from lera_flow.pipeline.wiring import parse_ref
from lera_flow.yaml_source import display_path


def describe_decoding(decoding: Decoding) -> str:
    settings = decoding.model_dump(exclude_none=True)
    if decoding.temperature is None:
        settings = {"temperature": "provider-default", **settings}
    return " ".join(f"{k}={v}" for k, v in settings.items())


def side_by_side(pipeline: Pipeline) -> list[list[str]]:
    """Groups of stages at the same depth of the graph (each after all it reads): the
    runner calls the stages of a group at once."""
    depth: dict[str, int] = {}
    for stage in pipeline.stages:  # dependency order
        reads = [r.name for r in map(parse_ref, stage.node.inputs.values()) if r is not None and r.source == "stage"]
        depth[stage.id] = 1 + max((depth[r] for r in reads), default=0)
    groups: dict[int, list[str]] = {}
    for stage_id, level in depth.items():
        groups.setdefault(level, []).append(stage_id)
    return [g for _, g in sorted(groups.items()) if len(g) > 1]


def describe(pipeline: Pipeline) -> str:
    """The text ``show`` prints for ``pipeline``."""
    spec = pipeline.spec
    kinds = {s.id: s.spec.output for s in pipeline.stages}
    lines = [f"pipeline {spec.name}: {spec.description}".rstrip(": ")]
    if pipeline.source is not None:
        lines.append(f"  file:          {display_path(pipeline.source)}")
    lines.append(f"  action schema: {spec.action_schema}")
    lines.append(f"  sees images:   {'yes' if pipeline.uses_image else 'no'}")
    if pipeline.uses_frame_history:
        frames = spec.frames
        lines.append(f"  frames:        the last {frames.count}, {frames.stride} apart (one per executed action)")
    for group in side_by_side(pipeline):
        lines.append(f"  side by side: {', '.join(group)} (neither reads the other)")
    lines.append("")
    for number, stage in enumerate(pipeline.stages, start=1):
        source = display_path(stage.spec.source) if stage.spec.source else "?"
        lines.append(f"{number}. {stage.id}  (spec {stage.spec.name}, {source})")
        lines.append(f"     model:    {stage.model or '(the run model)'}")
        output = stage.spec.output + (f", {stage.reasks} re-ask(s) on parse errors" if stage.spec.output == "plan" else "")
        lines.append(f"     output:   {output}")
        lines.append(f"     decoding: {describe_decoding(stage.decoding)}")
        if stage.vote is not None:
            lines.append(f"     samples:  {stage.samples} (each its own call), vote: {stage.vote}")
        lines.append("     inputs:")
        width = max((len(slot) for slot in stage.spec.inputs), default=0)
        for slot, slot_spec in stage.spec.inputs.items():
            wire = stage.node.inputs.get(slot)
            if wire is None:
                source_text = "(not wired, optional)"
            else:
                ref = parse_ref(wire)
                kind = AGENT_INPUTS.get(ref.name) if ref and ref.source == "input" else kinds.get(ref.name if ref else "")
                source_text = f"<- {wire} ({kind})"
            lines.append(f"       {slot.ljust(width)}  {slot_spec.kind:<6}  {source_text}")
    out_kind = kinds.get(pipeline.output_stage, "?")
    lines.append("")
    lines.append(f"output: {spec.output} ({out_kind})")
    return "\n".join(lines)


def main(args: argparse.Namespace) -> int:
    from lera_flow.pipeline.loader import load_pipeline

    pipeline = load_pipeline(
        args.pipeline,
        search_path=args.search_path,
        overrides=args.overrides,
        default_model=args.model,
    )
    if args.json:
        import json

        from lera_flow.evaluation.harness import describe_pipeline

        print(json.dumps(describe_pipeline(pipeline, args.model), indent=2))
    else:
        print(describe(pipeline))
    return 0
