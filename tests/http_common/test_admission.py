"""Admission: the limit of calls in flight, the Retry-After estimate and the drain."""

from __future__ import annotations

import pytest

from lera_flow.errors import ServiceBusy, ServiceUnavailable
from lera_flow.http_common.admission import DRAIN_RETRY_AFTER_S, Gate


def test_the_gate_admits_up_to_its_limit_then_answers_busy() -> None:
    gate = Gate(2)
    gate.admit()
    gate.admit()
    with pytest.raises(ServiceBusy, match="all 2 slots") as info:
        gate.admit()
    assert info.value.retry_after_s == 1.0 and info.value.status == 429  # no latency seen yet: 1 s
    gate.release(0.4)
    gate.admit()
    assert gate.in_flight == 2


def test_retry_after_is_the_median_of_recent_latencies() -> None:
    gate = Gate(1)
    for latency in (0.5, 0.5, 30.0, 0.6, 0.5):  # one slow outlier (a first call importing litellm)
        gate.admit()
        gate.release(latency)
    gate.admit()
    with pytest.raises(ServiceBusy) as info:
        gate.admit()
    assert info.value.retry_after_s == 0.5


def test_a_draining_gate_refuses_everything_with_503() -> None:
    gate = Gate(4)
    gate.admit()
    gate.start_draining()
    with pytest.raises(ServiceUnavailable, match="shutting down") as info:
        gate.admit()
    assert info.value.retry_after_s == DRAIN_RETRY_AFTER_S and info.value.status == 503
    assert gate.wait_quiet(quiet_s=0.0, timeout_s=0.05) is False  # one call is still in flight
    gate.release()
    assert gate.wait_quiet(quiet_s=0.0, timeout_s=5.0) is True
