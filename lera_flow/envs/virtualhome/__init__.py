"""VirtualHome-ChaOS: household tasks with changed container states (``VirtualHomeEnv``).

Importing this package does not import the simulator; building a
``VirtualHomeEnv`` does (``eai-eval``, installed with ``pip install --no-deps
"eai-eval==1.0.5"``). ``describe_tasks()`` is what ``lera-flow tasks --env
virtualhome`` prints; it reads only the shipped dataset.
"""

from __future__ import annotations

from lera_flow.envs.virtualhome.dataset import DATASET_VERSION, load_dataset
from lera_flow.envs.virtualhome.env import VirtualHomeEnv
from lera_flow.envs.virtualhome.simulator import INSTALL_COMMAND

__all__ = ["DATASET_VERSION", "INSTALL_COMMAND", "VirtualHomeEnv", "describe_tasks", "load_dataset"]


def describe_tasks() -> str:
    """A summary of the dataset: counts per task type and change kind, then every episode."""
    from lera_flow.envs.virtualhome.summary import summary_text

    return summary_text(load_dataset())
