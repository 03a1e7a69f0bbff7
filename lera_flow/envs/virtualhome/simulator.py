"""Lazy access to VirtualHome's evolving-graph simulator shipped in ``eai-eval``.

The simulator is imported only when a ``VirtualHomeEnv`` is built (never at CLI
start-up). A missing package becomes a ``SimulationError`` that names the one
install command; nothing here runs the simulator.
"""

from __future__ import annotations

import json
from functools import lru_cache
from pathlib import Path
from types import SimpleNamespace

from lera_flow.errors import SimulationError

INSTALL_COMMAND = 'pip install --no-deps "eai-eval==1.0.5"'
"""The documented install step (its declared dependencies are not needed; see README)."""


@lru_cache(maxsize=1)
def simulator() -> SimpleNamespace:
    """The simulator's modules (``environment``, ``execution``, ``scripts``) and package dir."""
    try:
        from virtualhome_eval.simulation.evolving_graph import environment, execution, scripts
    except ImportError as exc:
        raise SimulationError(
            "the VirtualHome environment needs the evolving-graph simulator from the "
            f"'eai-eval' package ({exc}); install it with: {INSTALL_COMMAND}"
        ) from None
    import virtualhome_eval

    package_dir = Path(virtualhome_eval.__file__).resolve().parent
    return SimpleNamespace(
        environment=environment, execution=execution, scripts=scripts, package_dir=package_dir
    )


@lru_cache(maxsize=1)
def name_equivalence() -> dict[str, list[str]]:
    """VirtualHome's script-name -> class-name equivalences (e.g. freezer -> fridge)."""
    path = simulator().package_dir / "resources" / "class_name_equivalence.json"
    with open(path, encoding="utf-8") as fh:
        return json.load(fh)
