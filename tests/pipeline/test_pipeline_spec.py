"""Pipeline values: which frames a frame history shows."""

from __future__ import annotations

import pytest
from pydantic import ValidationError

from lera_flow.pipeline.pipeline_spec import FrameHistory


def test_the_newest_frame_and_every_stride_th_before_it_oldest_first() -> None:
    frames = list(range(10))
    assert FrameHistory().pick(frames) == (9,)
    assert FrameHistory(count=4).pick(frames) == (6, 7, 8, 9)
    assert FrameHistory(count=3, stride=4).pick(frames) == (1, 5, 9)


def test_a_short_history_gives_fewer_frames_but_always_the_newest() -> None:
    assert FrameHistory(count=4, stride=2).pick([0, 1, 2]) == (0, 2)
    assert FrameHistory(count=4).pick([7]) == (7,)
    assert FrameHistory(count=4).pick([]) == ()


def test_counts_and_strides_are_validated() -> None:
    with pytest.raises(ValidationError):
        FrameHistory(count=0)
    with pytest.raises(ValidationError):
        FrameHistory(stride=0)
    with pytest.raises(ValidationError):
        FrameHistory(frames=4)  # type: ignore[call-arg]
