"""``VirtualHomeEnv``: the generated VirtualHome-ChaOS suite behind the ``Environment`` protocol.

One task per episode of the shipped dataset (``task_id`` = episode id, one run:
run 0), family = task type. Stepping is ``VirtualHomeBase``'s; ``goal_status``
checks the episode's edge and state goals; ``observe`` gives the graph as text
and, when asked, a schematic picture; ``reference_hints`` gives the privileged
planner's plan from the true state. ``build_env`` picks the environment for
the options (this suite, the EAI suite or a task file).
"""

from __future__ import annotations

from functools import cached_property
from typing import Any, Sequence

from lera_flow.action_schemas.plan import Action, Plan
from lera_flow.envs.base import GoalStatus, Observation, Task
from lera_flow.envs.virtualhome.chaos_dataset import ChaosDataset, Episode, load_dataset
from lera_flow.envs.virtualhome.env_base import VirtualHomeBase
from lera_flow.envs.virtualhome.observation import observation_text
from lera_flow.envs.virtualhome.options import VirtualHomeOptions
from lera_flow.envs.virtualhome.reference import reference_actions, scene_facts
from lera_flow.envs.virtualhome.schematic import draw_schematic
from lera_flow.envs.virtualhome.script import plan_from_lines
from lera_flow.envs.virtualhome.start_graph import SceneFactory
from lera_flow.envs.virtualhome.state_view import StateView
from lera_flow.envs.virtualhome.vocabulary import EVERYDAY_NAMES, name_table, object_names
from lera_flow.errors import SimulationError, UsageError
from lera_flow.messages import ReferenceHints


def options_from(options: VirtualHomeOptions | None, values: dict[str, Any]) -> VirtualHomeOptions:
    """``options`` with keyword overrides, validated like ``--env-opt`` values."""
    if options is not None and not values:
        return options
    from lera_flow.option_assignments import validate_options

    base = options.model_dump() if options is not None else {}
    return validate_options({**base, **values}, VirtualHomeOptions, flag="--env-opt",
                            owner="environment 'virtualhome'")


def build_env(options: VirtualHomeOptions | None = None, **values: Any) -> VirtualHomeBase:
    """The VirtualHome environment the options ask for: ``suite=chaos`` (default), ``suite=eai``,
    or the user's own task file (``dataset=PATH``)."""
    options = options_from(options, values)
    if options.tasks_from != "chaos":
        from lera_flow.envs.virtualhome.env_graph_tasks import GraphTasksEnv

        return GraphTasksEnv(options)
    return VirtualHomeEnv(options)


class VirtualHomeEnv(VirtualHomeBase):
    """VirtualHome-ChaOS on the evolving-graph simulator (see the module docstring)."""

    suite_label = "VirtualHome-ChaOS"

    def __init__(self, options: VirtualHomeOptions | None = None, **values: Any) -> None:
        """``options`` (or its fields as keywords)."""
        super().__init__()
        self.options = options_from(options, values)
        if self.options.tasks_from != "chaos":
            raise UsageError("VirtualHomeEnv serves the chaos suite; use build_env (or make_env) for other suites")
        self.dataset: ChaosDataset = load_dataset()
        self._factory = SceneFactory(self.dataset.scene)  # imports the simulator
        self._episodes = {e.episode_id: e for e in self.dataset.episodes}
        characters = [n.id for n in self.dataset.scene.nodes if n.class_name == "character"]
        if not characters:
            raise SimulationError("the VirtualHome scene has no character node")
        self._character = characters[0]
        self._kitchen = self._kitchen_containers()

    # -- tasks ---------------------------------------------------------------

    @cached_property
    def _tasks(self) -> dict[int, Task]:
        return {e.episode_id: self._make_task(e) for e in self.dataset.episodes}

    def tasks(self) -> Sequence[Task]:
        return tuple(self._tasks.values())

    def _make_task(self, episode: Episode) -> Task:
        view = StateView(self._factory.state(episode.changes), self._character)
        names = object_names(self.dataset.scene, episode)
        return Task(
            task_id=episode.episode_id,
            instruction=episode.instruction,
            objects=names,
            plan=plan_from_lines(episode.plan),
            goals=tuple(view.describe_goal(g) for g in episode.goals),
            family=episode.task_type,
            info={
                "seed": episode.seed,
                "base_task": episode.base_task,
                "task_type": episode.task_type,
                "variant": episode.variant,
                "change_kind": episode.change_kind,
                "expected_failure_step": (
                    episode.expected_failure.step if episode.expected_failure else None
                ),
                "dataset": self.dataset.version,
                "vocabulary": name_table(names),
            },
        )

    def _kitchen_containers(self) -> list[int]:
        """Openable containers in the room of the microwave (the kitchen area)."""
        scene = self.dataset.scene
        rooms = {n.id for n in scene.nodes if n.category == "Rooms"}
        room_of = {a: b for a, rel, b in scene.edges if rel == "INSIDE" and b in rooms}
        microwave = next((n.id for n in scene.nodes if n.class_name == "microwave"), None)
        kitchen = room_of.get(microwave) if microwave is not None else None
        return [
            n.id
            for n in scene.nodes
            if room_of.get(n.id) == kitchen and {"CAN_OPEN", "CONTAINERS"} <= set(n.properties)
        ]

    # -- protocol ------------------------------------------------------------

    def _task(self, task_id: int) -> Task | None:
        return self._tasks.get(task_id)

    def _task_count(self) -> int:
        return len(self._episodes)

    def _start_state(self, task_id: int) -> Any:
        return self._factory.state(self._episodes[task_id].changes)

    def _character_id(self) -> int:
        return self._character

    def _goal_checks(self, view: StateView) -> tuple[GoalStatus, ...]:
        return tuple(
            GoalStatus(goal=view.describe_goal(g), satisfied=view.goal_holds(g)) for g in self.episode.goals
        )

    def observe(self, *, image: bool) -> Observation:
        episode = self._require_episode()
        view = self._view()
        containers = self._relevant_containers(episode)
        names = self._everyday_names(containers)
        text = observation_text(view, object_id=episode.object_id, container_ids=containers, names=names)
        picture = None
        if image:
            picture = draw_schematic(view, object_id=episode.object_id, container_ids=containers, names=names)
        return Observation(text=text, image=picture)

    def reference_hints(self, failed_action: Action | None, remaining_plan: Plan) -> ReferenceHints:
        from lera_flow.action_schemas.render import render_action

        episode = self._require_episode()
        view = self._view()
        needs_on = any(g.subject == episode.container_id and g.state == "ON" for g in episode.goals)
        actions = reference_actions(view, episode.object_id, episode.container_id, needs_on)
        return ReferenceHints(
            plan=tuple(render_action(a) for a in actions),
            facts=tuple(scene_facts(view, episode.object_id, episode.container_id)),
            failure=self._failure_text(failed_action),
        )

    # -- extras (not part of the protocol) -------------------------------------

    @property
    def episode(self) -> Episode:
        return self._require_episode()

    def _require_episode(self) -> Episode:
        return self._episodes[self.current_task().task_id]

    def _relevant_containers(self, episode: Episode) -> list[int]:
        ids = [episode.container_id] + self._kitchen
        if episode.closed_container_id is not None:
            ids.append(episode.closed_container_id)
        return list(dict.fromkeys(ids))

    def _everyday_names(self, ids: list[int]) -> dict[int, str]:
        view = self._view()
        out = {}
        for node_id in ids:
            node = view.node(node_id)
            if node is not None and node.class_name in EVERYDAY_NAMES:
                out[node_id] = EVERYDAY_NAMES[node.class_name]
        return out
