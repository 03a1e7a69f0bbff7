"""Load a pipeline file into a validated ``Pipeline`` with stages in execution order.

Reads the YAML with positions, applies ``--set`` overrides, validates it into
``PipelineSpec`` and then checks the graph: the action schema and every stage
spec exist, each wire names a real slot and a real source of a fitting kind,
required slots are wired, there is no cycle, every stage is read by someone
and the final output is a plan. Every problem is a located ``PipelineError``.
"""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import TYPE_CHECKING, Iterable, Sequence

from lera_flow import resources
from lera_flow.errors import PipelineError
from lera_flow.located_validation import parse_model
from lera_flow.lookup import closest, not_found
from lera_flow.messages import Decoding
from lera_flow.pipeline.overrides import apply_overrides
from lera_flow.pipeline.pipeline_spec import AGENT_INPUTS, Pipeline, PipelineSpec, ResolvedStage, StageNode
from lera_flow.pipeline.wiring import Ref, accepted_kinds, accepts, parse_ref
from lera_flow.stages.loader import find_stage_spec, load_stage_spec_file
from lera_flow.stages.stage_spec import StageSpec
from lera_flow.yaml_source import YamlSource, load_yaml_source

if TYPE_CHECKING:
    from lera_flow.action_schemas.action_schema import ActionSchema

SearchPath = Iterable[str | os.PathLike[str]]
RUN_MODEL = "${model}"
"""A node's ``model`` value meaning "the run's model" (same as leaving it out)."""
_STAGE_ID = re.compile(r"^[A-Za-z_][A-Za-z0-9_-]*$")
DEFAULT_ACTION_SCHEMA = "tabletop"
"""The schema of the default environment (``RunSpec.env``'s entry; a test keeps them equal), for
a pipeline loaded without an environment (``render``, ``replan``, ``serve``) that names none."""


def find_pipeline(name_or_path: str, search_path: SearchPath = ()) -> Path | None:
    return resources.find("pipelines", name_or_path, tuple(search_path))


def load_pipeline(
    name_or_path: str | os.PathLike[str],
    *,
    search_path: SearchPath = (),
    overrides: Sequence[str] = (),
    default_model: str | None = None,
    action_schema: "str | ActionSchema | None" = None,
) -> Pipeline:
    """Load, override, validate and resolve the pipeline ``name_or_path`` (a name or a file).

    Stage specs and action schemas are found on ``search_path``, then next to
    the pipeline file (``../stages``, ``../action_schemas`` when it sits in a
    ``pipelines/`` folder), then ``LERA_FLOW_PATH`` and the shipped files.
    ``overrides`` are ``KEY=VALUE`` strings applied before validation;
    ``default_model`` fills stages without a ``model`` or with ``${model}``;
    ``action_schema`` (an environment's: a name from its entry, or a schema already
    loaded, such as the one a remote server sent) replaces the file's unless an
    override sets it; with neither, the default environment's (``DEFAULT_ACTION_SCHEMA``).
    The result is ready to run: schema loaded, templates compiled, hashes computed.
    """
    search = tuple(search_path)
    name = os.fspath(name_or_path)
    path = find_pipeline(name, search)
    if path is None:
        raise not_found("pipeline", name, resources.available("pipelines", search), PipelineError,
                        near=Path(name).stem)
    if path.resolve().parent.name == "pipelines":
        # a pipeline file's sibling stages/ and action_schemas/ folders are searched too
        search = search + (path.resolve().parent.parent,)
    source = load_yaml_source(path, error=PipelineError)
    apply_overrides(source, overrides)
    spec = parse_model(source, PipelineSpec, error=PipelineError)
    given = None
    if action_schema is not None and not any(o.split("=", 1)[0].strip() == "action_schema" for o in overrides):
        given = None if isinstance(action_schema, str) else action_schema  # a --set action_schema= wins
        spec = spec.model_copy(update={"action_schema": action_schema if given is None else given.name})
    if spec.action_schema is None:  # loaded without an environment, and the file names none
        spec = spec.model_copy(update={"action_schema": DEFAULT_ACTION_SCHEMA})
    return _Validator(source, spec, search, default_model, schema=given).run(path)


class _Validator:
    """Graph checks over a parsed ``PipelineSpec``; each failure is located in the file."""

    def __init__(
        self, source: YamlSource, spec: PipelineSpec, search: tuple, default_model: str | None,
        schema: "ActionSchema | None" = None,
    ) -> None:
        self.schema = schema
        """A schema already loaded (not looked up by name on the search path)."""
        self.source = source
        self.spec = spec
        self.search = search
        self.default_model = default_model
        self.specs: dict[str, StageSpec] = {}

    def error(self, problem: str, where: tuple, at: str = "value", **kw: object) -> PipelineError:
        return PipelineError(problem, location=self.source.location(where, at=at), **kw)  # type: ignore[arg-type]

    def run(self, path: Path) -> Pipeline:
        if self.schema is None:
            self._check_action_schema()
        if not self.spec.stages:
            raise self.error("the pipeline has no stages", ("stages",), expected="at least one stage")
        for stage_id, node in self.spec.stages.items():
            self._check_stage_id(stage_id)
            self.specs[stage_id] = self._load_spec(stage_id, node)
        edges = {sid: self._check_inputs(sid, node) for sid, node in self.spec.stages.items()}
        output_stage = self._check_output()
        order = self._order(edges)
        self._check_unused(edges, output_stage)
        stages = tuple(self._resolve(sid) for sid in order)
        from lera_flow.action_schemas.prompting import prompt_texts
        from lera_flow.action_schemas.schema_file import load_action_schema

        schema = self.schema or load_action_schema(self.spec.action_schema, self.search)
        return Pipeline(spec=self.spec, stages=stages, output_stage=output_stage, source=path.resolve(),
                        action_schema=schema, schema_hash=schema.content_hash(),
                        schema_texts=prompt_texts(schema))

    def _check_action_schema(self) -> None:
        name = self.spec.action_schema
        if resources.find("action_schemas", name, self.search) is None:
            raise not_found("action schema", name, resources.available("action_schemas", self.search),
                            PipelineError, location=self.source.location(("action_schema",), at="value"))

    def _check_stage_id(self, stage_id: str) -> None:
        if not _STAGE_ID.match(stage_id) or stage_id == "input":
            raise self.error(
                f"bad stage name {stage_id!r}",
                ("stages", stage_id),
                at="key",
                expected="letters, digits, '_' or '-', not starting with a digit, and not 'input'",
            )

    def _load_spec(self, stage_id: str, node: StageNode) -> StageSpec:
        if resources.escapes_folder(node.uses):
            raise self.error(
                f"stage {stage_id!r} uses {node.uses!r}, a path outside the search path",
                ("stages", stage_id, "uses"),
                expected="a stage name (found on the search path) or a relative path without '..'",
            )
        path = find_stage_spec(node.uses, self.search)
        if path is None:
            raise not_found("stage spec", node.uses, resources.available("stages", self.search), PipelineError,
                            problem=f"stage {stage_id!r} uses unknown stage spec {node.uses!r}",
                            location=self.source.location(("stages", stage_id, "uses"), at="value"))
        return load_stage_spec_file(path)

    def _check_inputs(self, stage_id: str, node: StageNode) -> list[str]:
        """Check one stage's wiring; return the stages it reads."""
        spec = self.specs[stage_id]
        reads: list[str] = []
        for slot, wire in node.inputs.items():
            where = ("stages", stage_id, "inputs", slot)
            slot_spec = spec.inputs.get(slot)
            if slot_spec is None:
                raise self.error(
                    f"stage {stage_id!r}: spec {spec.name!r} has no input slot {slot!r}",
                    where,
                    at="key",
                    expected="one of " + ", ".join(spec.inputs),
                    suggestion=closest(slot, spec.inputs),
                )
            ref = self._check_ref(wire, where, stage_id)
            kind = self._source_kind(ref)
            if not accepts(slot_spec.kind, kind):
                raise self.error(
                    f"stage {stage_id!r}: input {slot!r} is {_article(slot_spec.kind)} {slot_spec.kind} slot, "
                    f"but {wire} is {_article(kind)} {kind}",
                    where,
                    got=kind,
                    expected=" or ".join(accepted_kinds(slot_spec.kind)),
                )
            if ref.source == "stage":
                reads.append(ref.name)
        missing = [s for s, i in spec.inputs.items() if i.required and s not in node.inputs]
        if missing:
            at_inputs = ("stages", stage_id, "inputs")
            where = at_inputs if at_inputs in self.source.spans else ("stages", stage_id)
            raise self.error(
                f"stage {stage_id!r}: required input {missing[0]!r} of spec {spec.name!r} is not wired",
                where,
                at="key",
                expected=f"{missing[0]}: input.<name> or <stage>.output "
                f"({spec.inputs[missing[0]].kind})",
            )
        for field in ("reasks", "samples", "vote"):
            if getattr(node, field) is not None and spec.output != "plan":
                raise self.error(
                    f"stage {stage_id!r}: {field!r} only applies to stages whose output is a plan",
                    ("stages", stage_id, field),
                    at="key",
                    got=f"spec {spec.name!r} outputs {spec.output}",
                )
        return reads

    def _check_ref(self, wire: str, where: tuple, stage_id: str) -> Ref:
        ref = parse_ref(wire)
        if ref is None:
            suggestion = None
            head = wire.split(".", 1)[0]
            if head in self.spec.stages:
                suggestion = f"{head}.output"
            raise self.error(
                f"bad wire {wire!r}",
                where,
                expected="'input.<name>' or '<stage>.output'",
                suggestion=suggestion,
            )
        if ref.source == "input" and ref.name not in AGENT_INPUTS:
            raise self.error(
                f"unknown pipeline input {wire!r}",
                where,
                expected="input." + " | input.".join(AGENT_INPUTS),
                suggestion=_prefixed("input.", closest(ref.name, AGENT_INPUTS)),
            )
        if ref.source == "stage" and ref.name not in self.spec.stages:
            others = [s for s in self.spec.stages if s != stage_id]
            raise self.error(
                f"{wire!r} refers to a stage that does not exist",
                where,
                expected="one of " + ", ".join(f"{s}.output" for s in others),
                suggestion=_prefixed("", closest(ref.name, others), ".output"),
            )
        return ref

    def _source_kind(self, ref: Ref) -> str:
        if ref.source == "input":
            return AGENT_INPUTS[ref.name]
        return self.specs[ref.name].output

    def _check_output(self) -> str:
        where = ("output",)
        ref = parse_ref(self.spec.output)
        if ref is None or ref.source != "stage":
            raise self.error(
                f"bad pipeline output {self.spec.output!r}", where, expected="'<stage>.output'"
            )
        if ref.name not in self.spec.stages:
            raise self.error(
                f"pipeline output {self.spec.output!r} refers to a stage that does not exist",
                where,
                expected="one of " + ", ".join(f"{s}.output" for s in self.spec.stages),
                suggestion=_prefixed("", closest(ref.name, self.spec.stages), ".output"),
            )
        kind = self.specs[ref.name].output
        if kind != "plan":
            plan_stages = [s for s, sp in self.specs.items() if sp.output == "plan"]
            raise self.error(
                f"the final output must be a plan, but stage {ref.name!r} "
                f"(spec {self.specs[ref.name].name!r}) outputs {kind}",
                where,
                got=kind,
                expected="the output of a stage whose spec has 'output: plan'"
                + (f" ({', '.join(plan_stages)})" if plan_stages else ""),
            )
        return ref.name

    def _order(self, edges: dict[str, list[str]]) -> list[str]:
        """Stages so that each comes after those it reads; ties keep file order."""
        order: list[str] = []
        done: set[str] = set()
        pending = list(self.spec.stages)
        while pending:
            ready = next((s for s in pending if all(d in done for d in edges[s])), None)
            if ready is None:
                cycle = _find_cycle(pending, edges)
                first, second = cycle[0], cycle[1]
                slot = next(
                    s for s, w in self.spec.stages[second].inputs.items() if w == f"{first}.output"
                )
                raise self.error(
                    "the stages form a cycle: " + " -> ".join(cycle),
                    ("stages", second, "inputs", slot),
                    expected="each stage reads only stages that run before it",
                )
            order.append(ready)
            done.add(ready)
            pending.remove(ready)
        return order

    def _check_unused(self, edges: dict[str, list[str]], output_stage: str) -> None:
        read = {d for deps in edges.values() for d in deps}
        for stage_id in self.spec.stages:
            if stage_id != output_stage and stage_id not in read:
                raise self.error(
                    f"stage {stage_id!r} is unused: no stage reads {stage_id}.output "
                    "and it is not the pipeline output",
                    ("stages", stage_id),
                    at="key",
                    expected=f"wire {stage_id}.output into a later stage, or remove the stage",
                )

    def _resolve(self, stage_id: str) -> ResolvedStage:
        node = self.spec.stages[stage_id]
        spec = self.specs[stage_id]
        override = node.decoding.model_dump(exclude_none=True)
        decoding = Decoding.model_validate({**spec.decoding.model_dump(), **override})
        model = node.model if node.model not in (None, RUN_MODEL) else self.default_model
        from lera_flow.stages.render import template_hash

        parse = node.parse or self.spec.parse or spec.parse
        reasks = node.reasks if node.reasks is not None else spec.reasks
        reask_on = node.reask_on if node.reask_on is not None else spec.reask_on
        return ResolvedStage(
            id=stage_id,
            node=node.model_copy(update={"model": model}),
            spec=spec,
            decoding=decoding,
            reasks=0 if spec.output != "plan" or parse == "strict" else reasks,
            max_output_chars=node.max_output_chars or spec.max_output_chars,
            reask_on=reask_on,
            outcome_reasks=reasks if reask_on and not (parse == "strict" and spec.output == "plan") else 0,
            parse=parse,
            model=model,
            template_hash=template_hash(spec),
            samples=node.samples or 1,
            vote=node.vote or ("majority" if (node.samples or 1) > 1 else None),
        )


def _article(word: str) -> str:
    return "an" if word[:1] in "aeiou" else "a"


def _prefixed(prefix: str, word: str | None, suffix: str = "") -> str | None:
    return f"{prefix}{word}{suffix}" if word is not None else None


def _find_cycle(pending: list[str], edges: dict[str, list[str]]) -> list[str]:
    """A cycle among ``pending`` stages, as ``[a, b, ..., a]`` in reading direction."""
    remaining = set(pending)
    start = pending[0]
    # Walk "is read by" backwards: follow a dependency that is itself blocked.
    path = [start]
    seen = {start: 0}
    current = start
    while True:
        current = next(d for d in edges[current] if d in remaining)
        if current in seen:
            loop = path[seen[current]:] + [current]
            loop.reverse()  # dependencies first: a -> b means b reads a
            return loop
        seen[current] = len(path)
        path.append(current)
