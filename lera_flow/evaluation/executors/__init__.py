"""Executors: how a run's episodes are spread over threads, processes or a Ray cluster.

Every executor takes the same ``WorkerRecipe`` (what a worker builds once: the
environment, pipelines, router) and the same episode keys, calls
``on_record`` in the calling thread as episodes finish, and shares the run's
limits (calls in flight, budget) across all its workers. ``local`` runs
``--jobs`` processes of many threads each; ``ray`` runs actors on a cluster.
"""

from lera_flow.evaluation.executors.base import EpisodeRunner, OnRecord, WorkerRecipe

__all__ = ["EpisodeRunner", "OnRecord", "WorkerRecipe"]
