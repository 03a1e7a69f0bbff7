"""The agents of a local Ray instance die with the lera-flow process that started it, even by ``kill -9``.

Ray's own fate sharing stops its control store and raylet, but the raylet's agents
(``ray::DashboardAgent``, ``ray::RuntimeEnvAgent``) first try for 60 s to report to
the dead control store. ``reap_agents_with_us(raylet_pid)`` starts a tiny watcher
process holding the read end of a pipe whose write end only this process has;
when it reads end-of-file (this process is gone), it kills those agents. Linux only.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

AGENTS = (b"ray::DashboardAgent", b"ray::RuntimeEnvAgent")
_WATCHER = """
import os, sys
fd, pids = int(sys.argv[1]), [int(p) for p in sys.argv[2:]]
while os.read(fd, 1):
    pass
for pid in pids:  # the lera-flow process is gone: so are the agents it left
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as f:
            if f.read().startswith((b"ray::DashboardAgent", b"ray::RuntimeEnvAgent")):
                os.kill(pid, 9)
    except OSError:
        pass
"""
_KEEP: list[int] = []
"""Write ends of the watchers' pipes: open for as long as this process lives."""


def agents_of(raylet_pid: int) -> list[int]:
    """The agent processes the raylet ``raylet_pid`` started."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            parent = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
            if parent == raylet_pid and (entry / "cmdline").read_bytes().startswith(AGENTS):
                found.append(int(entry.name))
        except (OSError, ValueError, IndexError):
            continue
    return found


def reap_agents_with_us(raylet_pid: int) -> None:
    """Kill the raylet's agents as soon as this process ends, however it ends."""
    if not sys.platform.startswith("linux"):
        return
    pids = agents_of(raylet_pid)
    if not pids:
        return
    read_end, write_end = os.pipe()  # not inheritable: no other child keeps the pipe open
    subprocess.Popen([sys.executable, "-c", _WATCHER, str(read_end), *map(str, pids)], pass_fds=(read_end,),
                     start_new_session=True, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                     stderr=subprocess.DEVNULL)
    os.close(read_end)
    _KEEP.append(write_end)
