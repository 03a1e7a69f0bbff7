"""lera-flow: replanning with visual feedback (LERa) as YAML pipelines of prompt stages.

The public Python API is small: ``replan`` (a new plan) and ``replan_result``
(the whole record) for robot integrators, plus the typed values ``Action`` and
``Plan``. Heavy parts (litellm, pybullet) are
imported only when used.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

if TYPE_CHECKING:
    from lera_flow.action_schemas.plan import Action, Plan

__all__ = ["Action", "Plan", "replan", "replan_result", "__version__"]


def __getattr__(name: str) -> Any:
    if name in ("Action", "Plan"):
        from lera_flow.action_schemas import plan

        return getattr(plan, name)
    if name in ("replan", "replan_result"):
        from lera_flow.pipeline import api

        return getattr(api, name)
    raise AttributeError(name)
