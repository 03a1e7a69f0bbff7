"""The replanning service (``lera-flow serve``): LERa pipelines behind an HTTP API for robots.

``create_app(settings)`` (``lera_flow.service.app``) builds the FastAPI app;
the request and response bodies are in ``lera_flow.service.models`` (light:
the client imports them). FastAPI and uvicorn come with the ``[serve]`` extra
and are imported only when a server is built; ``require_serve_extra`` says so.
"""

from __future__ import annotations

import importlib.util

from lera_flow.errors import UsageError

SERVE_EXTRA = ("fastapi", "uvicorn", "multipart")


def require_serve_extra() -> None:
    """A ``UsageError`` naming the install command when the ``[serve]`` extra is missing."""
    missing = [name for name in SERVE_EXTRA if importlib.util.find_spec(name) is None]
    if missing:
        raise UsageError(
            f"lera-flow's HTTP servers need {', '.join(missing)}: pip install 'lera-flow[serve]'"
        )
