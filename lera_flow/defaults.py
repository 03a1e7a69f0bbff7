"""The defaults every entry point shares, each defined once: model, pipeline, cache, calls in flight.

The CLI's flags, ``lera_flow.replan`` and ``ServiceSettings`` (and ``RouterSettings``'
fields) read these names; `tests/test_defaults.py` fails when one of them
carries a literal of its own. Values only: the settings models validate them.
"""

from __future__ import annotations

import os
from typing import Final

DEFAULT_MODEL = "reference"
"""The model of a run, a replan or a service request that names none: the offline reference
replanner (privileged, not a VLM), so the first command works without a key."""

DEFAULT_PIPELINE = "lera"
"""The pipeline of a replan or a service request that names none, and of a run: Look, Explain, Replan."""

CACHE_MODE: Final = "record"
"""The response cache's mode: answer from the cache, call and store on a miss."""
CACHE_MODE_VARIABLE = "LERA_FLOW_CACHE"
"""The environment variable that changes ``CACHE_MODE`` for every entry point."""
CACHE_DIR = ".lera_cache"
"""The folder of the response cache, relative to the working directory."""
CACHE_DIR_VARIABLE = "LERA_FLOW_CACHE_DIR"
"""The environment variable that changes ``CACHE_DIR``."""

MAX_CONCURRENCY = 8
"""Model calls in flight over a whole run or server (and the service's replans in flight)."""

FAILED_ACTION = "failed_action"
"""What the failed action is called: the Python API's argument, the service's field and (as
``FAILED_ACTION_FLAG``) the command line's flag."""
FAILED_ACTION_FLAG = "--" + FAILED_ACTION.replace("_", "-")


def cache_mode() -> str:
    """The cache mode in effect when none is given: ``$LERA_FLOW_CACHE``, else ``CACHE_MODE``."""
    return os.environ.get(CACHE_MODE_VARIABLE, CACHE_MODE)


def cache_dir() -> str:
    """The cache folder in effect when none is given: ``$LERA_FLOW_CACHE_DIR``, else ``CACHE_DIR``."""
    return os.environ.get(CACHE_DIR_VARIABLE, CACHE_DIR)
