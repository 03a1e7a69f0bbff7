"""``GraphTasksEnv``: tasks that bring their own scene graph (the EAI suite, a user's task file).

Each task starts from its own graph (built once per graph and shared by the
task's ChaOS variants, which overlay their changes), its vocabulary holds
every object of that graph, its plan is read by the schema's parser, and its
goals are eai-eval-style ``TaskGoal``s. Observations list the objects the task
names; reference hints come from ``repair_plan`` on the true state.
"""

from __future__ import annotations

from collections import OrderedDict
from typing import Any, Sequence

from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.envs.base import GoalStatus, Observation, Task
from lera_flow.envs.virtualhome.env_base import VirtualHomeBase
from lera_flow.envs.virtualhome.graph_tasks import GraphTask, TaskSource
from lera_flow.envs.virtualhome.observation import task_objects_text
from lera_flow.envs.virtualhome.options import VirtualHomeOptions
from lera_flow.envs.virtualhome.reference import repair_plan
from lera_flow.envs.virtualhome.schema import action_schema
from lera_flow.envs.virtualhome.schematic import draw_schematic
from lera_flow.envs.virtualhome.script import parse_arg
from lera_flow.envs.virtualhome.simulator import simulator
from lera_flow.envs.virtualhome.start_graph import fresh_state, node_dict
from lera_flow.envs.virtualhome.state_view import StateView
from lera_flow.envs.virtualhome.vocabulary import graph_names, name_table
from lera_flow.errors import PlanError, SimulationError
from lera_flow.messages import ReferenceHints

_GRAPH_CACHE = 4
"""Simulator graphs kept per process (a task and its variants share one)."""


def open_source(options: VirtualHomeOptions) -> TaskSource:
    if options.tasks_from == "eai":
        from lera_flow.envs.virtualhome.eai_tasks import EaiSource

        return EaiSource()
    from lera_flow.envs.virtualhome.task_file import FileSource

    return FileSource(options.dataset or "")


class GraphTasksEnv(VirtualHomeBase):
    """VirtualHome tasks with a graph each (see the module docstring)."""

    def __init__(self, options: VirtualHomeOptions, source: TaskSource | None = None) -> None:
        super().__init__()
        self.options = options
        self.source = source if source is not None else open_source(options)
        self.suite_label = self.source.label
        self._specs = {t.task_id: t for t in self.source.tasks()}
        self._built: dict[int, Task] = {}
        self._graphs: OrderedDict[str, tuple[Any, int]] = OrderedDict()
        self._schema = action_schema()

    # -- tasks -----------------------------------------------------------------------

    def tasks(self) -> Sequence[Task]:
        return tuple(self._built_task(i) for i in self._specs)

    def spec(self, task_id: int) -> GraphTask:
        return self._specs[task_id]

    def scene_graph(self, task_id: int) -> Any:
        """The simulator's ``EnvironmentGraph`` a task starts from (before its ChaOS changes).
        Shared: a state is an overlay on it, so nothing may change it."""
        return self._graph(self._specs[task_id].graph)[0]

    def put_task(self, spec: GraphTask) -> None:
        """Add (or replace) a task; the variant generator tries its candidates this way."""
        self._specs[spec.task_id] = spec
        self._built.pop(spec.task_id, None)

    def _task(self, task_id: int) -> Task | None:
        return self._built_task(task_id) if task_id in self._specs else None

    def _task_count(self) -> int:
        return len(self._specs)

    def _built_task(self, task_id: int) -> Task:
        task = self._built.get(task_id)
        if task is None:
            task = self._built[task_id] = self._make_task(self._specs[task_id])
        return task

    def _make_task(self, spec: GraphTask) -> Task:
        from lera_flow.action_schemas.parser import parse_plan

        nodes = list(self.source.nodes(spec.graph)) + [node_dict(n) for n in spec.changes.add_nodes]
        classes = {n["id"]: n["class_name"] for n in nodes}
        names = graph_names((c, i) for i, c in classes.items())
        vocabulary = name_table(names)
        try:
            plan = parse_plan(spec.plan, self._schema, vocabulary)
        except PlanError as exc:
            raise SimulationError(f"{self.suite_label} task {spec.task_id}: its plan does not parse: {exc}") from None
        def name_of(node_id: int) -> str:
            return f"{classes[node_id]} ({node_id})" if node_id in classes else str(node_id)

        return Task(
            task_id=spec.task_id,
            instruction=spec.instruction,
            objects=names,
            plan=plan,
            goals=tuple(g.describe(name_of) for g in spec.goals),
            family=spec.family,
            info={"seed": 100 * spec.task_id, **spec.info, "vocabulary": vocabulary},
        )

    # -- protocol ---------------------------------------------------------------------

    def _start_state(self, task_id: int) -> Any:
        spec = self._specs[task_id]
        graph, _ = self._graph(spec.graph)
        return fresh_state(graph, spec.changes)

    def _character_id(self) -> int:
        return self._graph(self._spec().graph)[1]

    def _goal_checks(self, view: StateView) -> tuple[GoalStatus, ...]:
        def name_of(node_id: int) -> str:
            node = view.node(node_id)
            return node.name if node is not None else str(node_id)

        return tuple(
            GoalStatus(goal=g.describe(name_of), satisfied=g.holds(view, self._executed)) for g in self._spec().goals
        )

    def observe(self, *, image: bool) -> Observation:
        view = self._view()
        ids = self._task_object_ids()
        text = task_objects_text(view, ids)
        picture = draw_schematic(view, object_id=-1, container_ids=ids, names={}) if image else None
        return Observation(text=text, image=picture)

    def reference_hints(self, failed_action: Action | None, remaining_plan: Plan) -> ReferenceHints:
        from lera_flow.action_schemas.render import render_action

        view = self._view()
        actions = repair_plan(self._state, self._character_id(), remaining_plan.actions, self._executor)
        facts = [_fact(view, i) for i in self._task_object_ids()]
        return ReferenceHints(
            plan=tuple(render_action(a) for a in actions),
            facts=tuple(f for f in facts if f),
            failure=self._failure_text(failed_action),
        )

    # -- helpers ------------------------------------------------------------------------

    def _spec(self) -> GraphTask:
        return self._specs[self.current_task().task_id]

    def _graph(self, key: str) -> tuple[Any, int]:
        """The simulator graph for ``key`` and its character's id, built once per process."""
        cached = self._graphs.get(key)
        if cached is not None:
            self._graphs.move_to_end(key)
            return cached
        data = self.source.graph(key)
        characters = sorted(n["id"] for n in data["nodes"] if n["class_name"] == "character")
        if not characters:
            raise SimulationError(f"{self.suite_label}: graph {key!r} has no character node")
        graph = simulator().environment.EnvironmentGraph(data)
        self._graphs[key] = (graph, characters[0])
        while len(self._graphs) > _GRAPH_CACHE:
            self._graphs.popitem(last=False)
        return self._graphs[key]

    def _task_object_ids(self) -> list[int]:
        """The objects the task's plan and goals name, in order (rooms and the agent left out)."""
        task = self.current_task()
        ids: list[int] = []
        for action in task.plan:
            for arg in action.args:
                ref = parse_arg(arg)
                if ref is not None and ref.node_id is not None:
                    ids.append(ref.node_id)
        for goal in self._spec().goals:
            ids.extend(goal.node_ids())
        character = self._character_id()
        return [i for i in dict.fromkeys(ids) if i != character]


def _fact(view: StateView, node_id: int) -> str:
    from lera_flow.envs.virtualhome.observation import object_location, state_words

    node = view.node(node_id)
    if node is None or node.category == "Rooms":
        return ""
    states = ", ".join(state_words(node))
    return f"{node.name} is {object_location(view, node_id)}" + (f" ({states})" if states else "")
