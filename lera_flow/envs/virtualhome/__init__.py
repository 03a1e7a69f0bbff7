"""VirtualHome-ChaOS: household tasks with changed container states (``VirtualHomeEnv``).

Importing this package does not import the simulator; building a
``VirtualHomeEnv`` does (``eai-eval``, installed with ``pip install --no-deps
"eai-eval==1.0.5"``). ``describe_tasks()`` is what ``lera-flow tasks --env
virtualhome`` prints; it reads only the shipped dataset.
"""

from __future__ import annotations

from lera_flow.envs.entry import EnvironmentEntry
from lera_flow.envs.virtualhome.dataset import DATASET_VERSION, load_dataset
from lera_flow.envs.virtualhome.env import VirtualHomeEnv
from lera_flow.envs.virtualhome.options import VirtualHomeOptions
from lera_flow.envs.virtualhome.simulator import INSTALL_COMMAND

__all__ = [
    "DATASET_VERSION",
    "ENTRY",
    "INSTALL_COMMAND",
    "VirtualHomeEnv",
    "VirtualHomeOptions",
    "describe_tasks",
    "load_dataset",
]


def describe_tasks(options: VirtualHomeOptions | None = None) -> str:
    """A summary of the dataset: counts per task type and change kind, then every episode."""
    from lera_flow.envs.virtualhome.summary import summary_text

    return summary_text(load_dataset(options.dataset if options is not None else None))


ENTRY = EnvironmentEntry(
    name="virtualhome",
    description="VirtualHome-ChaOS household tasks on the evolving-graph simulator (eai-eval)",
    factory="lera_flow.envs.virtualhome.env:VirtualHomeEnv",
    options=VirtualHomeOptions,
    action_schema="virtualhome",
    runs_per_task=1,
    oracle_policy="skip",
    oracle_policy_reason=(
        "a ChaOS change blocks one step of the ground-truth plan; skipping it lets the "
        "Oracle still reach the goals the change does not touch, so GCR measures how much "
        "of the task survives the change"
    ),
    describe_tasks=describe_tasks,
)
