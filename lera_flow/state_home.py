"""Where lera-flow keeps files that outlive one command but belong to no project: the state directory.

``state_dir()`` is ``$XDG_STATE_HOME/lera-flow`` (default ``~/.local/state/lera-flow``),
so a service's trace never lands as an untracked file in a checkout. It only names the
folder; whoever writes there creates it.
"""

from __future__ import annotations

import os
from pathlib import Path


def state_dir() -> Path:
    """``$XDG_STATE_HOME/lera-flow``, or ``~/.local/state/lera-flow`` when it is unset or not absolute."""
    base = os.environ.get("XDG_STATE_HOME", "")
    root = Path(base) if os.path.isabs(base) else Path.home() / ".local" / "state"
    return root / "lera-flow"


def serve_trace_path() -> str:
    """The default trace file of ``lera-flow serve``."""
    return str(state_dir() / "serve.trace.jsonl")
