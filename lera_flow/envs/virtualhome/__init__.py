"""VirtualHome environments: the ChaOS suite, eai-eval's real tasks (EAI), and users' task files.

Importing this package does not import the simulator; building an environment
does (``eai-eval``, installed with ``pip install --no-deps "eai-eval==1.0.5"``).
``build_env(options)`` picks the environment for ``--env-opt suite=chaos|eai``
or ``dataset=PATH``; ``describe_tasks(options)`` is what ``lera-flow tasks
--env virtualhome`` prints, from task data alone.
"""

from __future__ import annotations

from lera_flow.envs.entry import EnvironmentEntry
from lera_flow.envs.virtualhome.chaos_dataset import DATASET_VERSION, load_dataset
from lera_flow.envs.virtualhome.env_chaos import VirtualHomeEnv, build_env
from lera_flow.envs.virtualhome.options import VirtualHomeOptions
from lera_flow.envs.virtualhome.schema import ACTION_SCHEMA
from lera_flow.envs.virtualhome.simulator import INSTALL_COMMAND

__all__ = [
    "DATASET_VERSION",
    "ENTRY",
    "INSTALL_COMMAND",
    "VirtualHomeEnv",
    "VirtualHomeOptions",
    "build_env",
    "describe_tasks",
    "load_dataset",
]


def describe_tasks(options: VirtualHomeOptions | None = None) -> str:
    """Counts per task type (or category) and change kind, then every episode."""
    from lera_flow.envs.virtualhome import summary

    options = options or VirtualHomeOptions()
    if options.tasks_from == "chaos":
        return summary.summary_text(load_dataset())
    if options.tasks_from == "eai":
        from lera_flow.envs.virtualhome.eai_tasks import CHANGE_KINDS, EaiSource, load_variants

        text = summary.graph_summary_text("VirtualHome EAI (eai-eval 1.0.5, TrimmedTestScene1)",
                                          EaiSource().tasks(), CHANGE_KINDS)
        return text + f"\n\nVariants: {load_variants().generator} (seed {load_variants().seed})."
    from lera_flow.envs.virtualhome.task_file import FileSource

    source = FileSource(options.dataset or "")
    return summary.graph_summary_text(f"Task file {source.label}", source.tasks())


ENTRY = EnvironmentEntry(
    name="virtualhome",
    description="VirtualHome household tasks on the evolving-graph simulator (eai-eval): "
    "the ChaOS suite, eai-eval's real tasks (suite=eai), or your own (dataset=PATH)",
    factory="lera_flow.envs.virtualhome.env_chaos:build_env",
    options=VirtualHomeOptions,
    action_schema=ACTION_SCHEMA,
    runs_per_task=1,
    oracle_policy="skip",
    oracle_policy_reason=(
        "in both suites a ChaOS change blocks one step of the ground-truth plan (unchanged tasks "
        "have no failing step); skipping that step, as the paper's text has it, lets the Oracle "
        "still reach the goals the change does not touch, so its GCR measures how much of a task "
        "survives the change, where stopping would also drop the goals later steps reach"
    ),
    describe_tasks=describe_tasks,
    text_observations=True,
)
