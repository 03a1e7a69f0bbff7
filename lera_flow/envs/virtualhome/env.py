"""``VirtualHomeEnv``: VirtualHome-ChaOS behind the ``Environment`` protocol.

One task per episode of the shipped dataset (``task_id`` = episode id, one run:
run 0), family = task type. ``execute`` runs one script step through
``CheckedExecutor``; ``goal_status`` checks the episode's edge and state goals;
``observe`` gives the graph as text and, when asked, a schematic picture;
``reference_hints`` gives the privileged planner's plan from the true state.
"""

from __future__ import annotations

from functools import cached_property
from typing import Any, Sequence

from lera_flow.envs.base import GoalStatus, Observation, StepOutcome, Task
from lera_flow.envs.virtualhome.dataset import ChaosDataset, Episode, load_dataset
from lera_flow.envs.virtualhome.executor import CheckedExecutor
from lera_flow.envs.virtualhome.graph import SceneFactory
from lera_flow.envs.virtualhome.observation import observation_text
from lera_flow.envs.virtualhome.options import VirtualHomeOptions
from lera_flow.envs.virtualhome.reference import reference_actions, scene_facts
from lera_flow.envs.virtualhome.schematic import draw_schematic
from lera_flow.envs.virtualhome.script import plan_from_lines
from lera_flow.envs.virtualhome.state_view import StateView
from lera_flow.envs.virtualhome.vocabulary import EVERYDAY_NAMES, name_table, object_names
from lera_flow.errors import SimulationError, UsageError
from lera_flow.messages import ReferenceHints
from lera_flow.schemas.plan import Action, Plan


class VirtualHomeEnv:
    """VirtualHome-ChaOS on the evolving-graph simulator (see the module docstring)."""

    name = "virtualhome"
    action_schema = "virtualhome"
    runs_per_task = 1
    text_observations = True
    """Models see the text view of the graph: there is no camera, only a schematic."""

    def __init__(self, options: VirtualHomeOptions | None = None, **values: Any) -> None:
        """``options`` (or its fields as keywords, e.g. ``VirtualHomeEnv(dataset=path)``)."""
        if options is None or values:
            from lera_flow.options import validate_options

            base = options.model_dump() if options is not None else {}
            options = validate_options({**base, **values}, VirtualHomeOptions, flag="--env-opt",
                                       owner="environment 'virtualhome'")
        self.options = options
        self.dataset: ChaosDataset = load_dataset(options.dataset)
        self._factory = SceneFactory(self.dataset.scene)  # imports the simulator
        self._executor = CheckedExecutor()
        self._episodes = {e.episode_id: e for e in self.dataset.episodes}
        characters = [n.id for n in self.dataset.scene.nodes if n.class_name == "character"]
        if not characters:
            raise SimulationError("the VirtualHome scene has no character node")
        self._character = characters[0]
        self._kitchen = self._kitchen_containers()
        self._state: Any = None
        self._episode: Episode | None = None
        self._last_message = ""

    # -- tasks ---------------------------------------------------------------

    @cached_property
    def _tasks(self) -> dict[int, Task]:
        return {e.episode_id: self._task(e) for e in self.dataset.episodes}

    def tasks(self) -> Sequence[Task]:
        return tuple(self._tasks.values())

    def _task(self, episode: Episode) -> Task:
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

    def reset(self, task_id: int, run: int) -> Task:
        if run != 0:
            raise UsageError(
                f"VirtualHome-ChaOS has one run per episode (run 0), got run {run}; use --runs 1"
            )
        episode = self._episodes.get(task_id)
        if episode is None:
            raise UsageError(
                f"unknown VirtualHome-ChaOS episode {task_id} (episodes 1..{len(self._episodes)})"
            )
        self._episode = episode
        self._state = self._factory.state(episode.changes)
        self._last_message = ""
        return self._tasks[task_id]

    def execute(self, action: Action) -> StepOutcome:
        self._require_episode()
        if action.name.lower() == "done":
            unmet = [g.goal for g in self.goal_status() if not g.satisfied]
            outcome = StepOutcome(
                success=not unmet, message="all goals hold" if not unmet else f"unmet: {'; '.join(unmet)}"
            )
        else:
            outcome, self._state = self._executor.step(self._state, action)
        self._last_message = outcome.message if not outcome.success else self._last_message
        return outcome

    def goal_status(self) -> tuple[GoalStatus, ...]:
        episode = self._require_episode()
        view = self._view()
        return tuple(
            GoalStatus(goal=view.describe_goal(g), satisfied=view.goal_holds(g)) for g in episode.goals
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
        from lera_flow.schemas.render import render_action

        episode = self._require_episode()
        view = self._view()
        needs_on = any(g.subject == episode.container_id and g.state == "ON" for g in episode.goals)
        actions = reference_actions(view, episode.object_id, episode.container_id, needs_on)
        failure = ""
        if failed_action is not None:
            failure = f"{failed_action} failed: {self._last_message}" if self._last_message else f"{failed_action} failed"
        return ReferenceHints(
            plan=tuple(render_action(a) for a in actions),
            facts=tuple(scene_facts(view, episode.object_id, episode.container_id)),
            failure=failure,
        )

    def close(self) -> None:
        self._state = None
        self._episode = None

    # -- extras (not part of the protocol) -------------------------------------

    @property
    def episode(self) -> Episode:
        return self._require_episode()

    def _view(self) -> StateView:
        return StateView(self._state, self._character)

    def _require_episode(self) -> Episode:
        if self._episode is None:
            raise SimulationError("call reset(task_id, run) before using the VirtualHome environment")
        return self._episode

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
