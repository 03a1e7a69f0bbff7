"""The environment server's sessions under leases: a session whose client stopped renewing it is
reaped (never while a call holds it), and a live lease is never dropped as idle."""

from __future__ import annotations

import pytest

from lera_flow.envs.remote.sessions import Sessions
from lera_flow.errors import ServiceBusy, UsageError
from tests.agent.fake_env import FakeEnv


def leased(sessions: Sessions) -> str:
    key = sessions.create()
    sessions.renew(key)
    return key


def test_an_expired_lease_is_reaped_but_never_during_a_call() -> None:
    sessions = Sessions(FakeEnv, max_sessions=2, idle_timeout_s=600, lease_s=5.0)
    busy, idle = leased(sessions), leased(sessions)
    for key in (busy, idle):
        sessions._sessions[key].renewed -= 10  # both missed their lease
    with sessions.use(busy):
        assert sessions.reap() == 1  # the one without a call in flight
        assert busy in sessions._sessions and idle not in sessions._sessions
    assert sessions.reap() == 0  # the call just renewed it
    unleased = sessions.create()  # a client without heartbeats: only the idle rule applies
    sessions._sessions[unleased].last_used -= 10
    assert sessions.reap() == 0 and len(sessions) == 2


def test_a_live_lease_is_never_dropped_as_idle_and_an_expired_one_makes_room() -> None:
    sessions = Sessions(FakeEnv, max_sessions=1, idle_timeout_s=1.0, lease_s=5.0)
    key = leased(sessions)
    sessions._sessions[key].last_used -= 100  # idle for long, but its client renews it
    with pytest.raises(ServiceBusy):
        sessions.create()
    sessions._sessions[key].renewed -= 10  # its client stopped renewing
    assert sessions.create() != key and key not in sessions._sessions
    with pytest.raises(UsageError, match="unknown session"):
        sessions.renew(key)
