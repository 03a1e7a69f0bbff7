"""A replan request taken from a simulator, for previewing prompts (``lera-flow render --example --env``).

``failure_inputs`` runs an environment's tasks, ground-truth plan and all, up
to the first action that fails, and returns the replan request the agent would
send at that point: its instruction, frame, observation and plans.
"""

from __future__ import annotations

from lera_flow.action_schemas.plan import Plan
from lera_flow.envs import get_entry
from lera_flow.errors import UsageError
from lera_flow.pipeline.result import ReplanInputs


def failure_inputs(env_name: str) -> ReplanInputs:
    """Run ``env_name``'s tasks until a ground-truth action fails; the replan request at that point."""
    entry = get_entry(env_name)
    env = entry.build()
    try:
        text_observations = entry.traits(env).text_observations
        for task in env.tasks():
            env.reset(task.task_id, 0)
            for index, action in enumerate(task.plan):
                if env.execute(action).success:
                    continue
                observation = env.observe(image=True)
                return ReplanInputs(
                    instruction=task.instruction,
                    image=observation.image,
                    observation=observation.text if text_observations else "",
                    executed_actions=Plan.of(task.plan.actions[:index]),
                    failed_action=action,
                    remaining_plan=Plan.of(task.plan.actions[index:]),
                    plan=task.plan,
                    objects=task.vocabulary,
                )
    finally:
        env.close()
    raise UsageError(f"no task of environment {env_name!r} fails without replanning; nothing to show")
