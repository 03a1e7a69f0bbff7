"""lera-flow: replanning with visual feedback (LERa) as YAML pipelines of prompt stages.

The public Python API is small: ``replan`` for robot integrators, plus the
typed values ``Action`` and ``Plan``. Heavy parts (litellm, pybullet) are
imported only when used.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

if TYPE_CHECKING:
    from lera_flow.schemas.plan import Action, Plan

__all__ = ["Action", "Plan", "replan", "__version__"]


def __getattr__(name: str) -> Any:
    if name in ("Action", "Plan"):
        from lera_flow.schemas import plan

        return getattr(plan, name)
    if name == "replan":
        from lera_flow.pipeline.api import replan

        return replan
    raise AttributeError(name)
