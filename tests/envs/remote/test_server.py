"""The environment server describes and serves the built-in environments (VirtualHome here:
text observations, its vocabulary; the tabletop is driven end to end in test_remote_run)."""

from __future__ import annotations

import pytest

from lera_flow.envs import get_entry
from lera_flow.envs.remote.env import RemoteEnv
from lera_flow.envs.remote.options import RemoteOptions
from lera_flow.envs.remote.server import create_env_app, info_of
from tests.servers import ThreadedServer


def test_info_of_the_built_ins_says_what_they_offer() -> None:
    tabletop, virtualhome = info_of(get_entry("tabletop")), info_of(get_entry("virtualhome"))
    assert (tabletop.action_schema, tabletop.runs_per_task, tabletop.text_observations) == ("tabletop", 10, False)
    assert (virtualhome.action_schema, virtualhome.runs_per_task, virtualhome.text_observations) == (
        "virtualhome", 1, True)
    assert tabletop.hints and virtualhome.hints


def test_virtualhome_over_http_equals_virtualhome_in_process() -> None:
    pytest.importorskip("virtualhome_eval")
    entry = get_entry("virtualhome")
    local = entry.build({})
    with ThreadedServer(create_env_app(lambda: entry.build({}), info_of(entry))) as server:
        remote = RemoteEnv(RemoteOptions(url=server.url))
        try:
            first = local.tasks()[0]
            task, expected = remote.reset(first.task_id, 0), local.reset(first.task_id, 0)
            assert task == expected and task.vocabulary == expected.vocabulary
            for action in task.plan.actions[:3]:
                assert remote.execute(action) == local.execute(action)
            assert remote.observe(image=False).text == local.observe(image=False).text != ""
            assert remote.goal_status() == local.goal_status()
            assert remote.info().text_observations is True and remote.info().runs_per_task == 1
        finally:
            remote.close()
            local.close()
