"""PyBullet, imported once and without the build-time banner it prints to stderr.

Every tabletop module imports ``pb`` (and ``pybullet_data``) from here, so a
``lera-flow`` command's stderr holds only what lera-flow has to say.
"""

from __future__ import annotations

import os
import sys
from types import ModuleType


def _import_quietly() -> ModuleType:
    if "pybullet" in sys.modules:
        return sys.modules["pybullet"]
    try:
        fd = sys.stderr.fileno()
    except (AttributeError, OSError, ValueError):  # no real stderr (captured): nothing to hide
        import pybullet

        return pybullet
    sys.stderr.flush()
    saved = os.dup(fd)
    try:
        with open(os.devnull, "w") as devnull:
            os.dup2(devnull.fileno(), fd)
            import pybullet
    finally:
        os.dup2(saved, fd)
        os.close(saved)
    return pybullet


pb = _import_quietly()

import pybullet_data  # noqa: E402  (after pybullet, which it does not need)

__all__ = ["pb", "pybullet_data"]
