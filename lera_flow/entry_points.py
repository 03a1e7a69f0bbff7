"""Plug-ins by name: the built-in targets of an entry-point group and the installed ones.

Environments (``lera_flow.environments``) and providers (``lera_flow.providers``)
are found the same way: built-ins first, so an uninstalled checkout finds them,
then every installed entry point of the group, which wins over a built-in.
"""

from __future__ import annotations

from typing import Mapping


def entry_point_targets(group: str, builtins: Mapping[str, str]) -> dict[str, str]:
    """Name -> ``'module:attr'`` for ``group``: ``builtins``, overridden by installed entry points."""
    from importlib.metadata import entry_points

    targets = dict(builtins)
    for point in entry_points(group=group):
        targets[point.name] = point.value
    return targets
