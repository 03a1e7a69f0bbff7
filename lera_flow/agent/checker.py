"""The agent's checker: the environment's reported verdict, optionally flipped.

Paper Table III's imperfect checker flips each verdict with probability p. The
flips come from the checker's own random stream seeded by (task, run), so they
never disturb the environment's drop or render streams.
"""

from __future__ import annotations

import numpy as np

_STREAM_TAG = 0xC4EC  # separates this stream from any other seeded by (task, run)


class Checker:
    """Turns the environment's reported verdicts into the agent's verdicts."""

    def __init__(self, flip_p: float, *, task: int, run: int) -> None:
        if not 0.0 <= flip_p <= 1.0:
            raise ValueError(f"checker flip probability must be in [0, 1], got {flip_p}")
        self.flip_p = flip_p
        self._rng = np.random.default_rng(np.random.SeedSequence([task, run, _STREAM_TAG]))

    def verdict(self, reported: bool) -> bool:
        """One draw per verdict (also when p is 0), so streams line up across p."""
        flip = bool(self._rng.random() < self.flip_p)
        return (not reported) if flip else reported
