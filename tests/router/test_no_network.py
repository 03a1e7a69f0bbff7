"""A replan opens no connection but to its provider: litellm uses its bundled copies.

Run in a fresh interpreter (litellm fetches its remote files once per process)
with every socket refused except the provider fake's own port; a refused
attempt (a cost map, Anthropic's beta headers, any name lookup) fails the test.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from tests.provider_fakes import ProviderFake
from tests.router.builders import PNG
from tests.router.test_wire import MODELS

ROOT = Path(__file__).resolve().parents[2]
GUARD = r"""
import json, socket, sys
allowed = ("127.0.0.1", int(sys.argv[1]))
refused = []
real_connect, real_getaddrinfo = socket.socket.connect, socket.getaddrinfo
def connect(self, address):
    if isinstance(address, tuple) and tuple(address[:2]) != allowed:
        refused.append(repr(address[:2]))
        raise OSError("refused by the test: " + repr(address[:2]))
    return real_connect(self, address)
def getaddrinfo(host, *args, **kwargs):
    if host not in ("127.0.0.1", b"127.0.0.1"):
        refused.append("resolve " + repr(host))
        raise socket.gaierror("refused by the test: " + repr(host))
    return real_getaddrinfo(host, *args, **kwargs)
socket.socket.connect, socket.getaddrinfo = connect, getaddrinfo
from lera_flow.cli import main
code = main(sys.argv[2:])
print("REFUSED=" + json.dumps(refused), file=sys.stderr)
sys.exit(code)
"""


@pytest.mark.parametrize("family", ["anthropic", "gemini", "openai"])
def test_a_replan_connects_to_its_provider_only(family: str, tmp_path: Path) -> None:
    frame = tmp_path / "frame.png"
    frame.write_bytes(PNG)
    plan = "locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'), done()"
    env = {k: v for k, v in os.environ.items() if not k.startswith("LITELLM_")}
    env.update(PYTHONPATH=str(ROOT), ANTHROPIC_API_KEY="sk-ant-test-0123456789", GEMINI_API_KEY="test-gemini-key",
               OPENAI_API_KEY="sk-test-0123456789")
    with ProviderFake(family, plan) as fake:
        port = fake.host.rpartition(":")[2]
        done = subprocess.run(
            [sys.executable, "-c", GUARD, port, "replan", "--instruction", "put the cyan block in the red bowl",
             "--image", str(frame), "--plan", plan, "--failed", "4", "--model", MODELS[family], "--api-base",
             fake.url, "--cache-mode", "off", "--objects", "cyan block,red bowl"],
            cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
        calls = len(fake.requests)
    refused = json.loads(done.stderr.rpartition("REFUSED=")[2] or "null")
    assert done.returncode == 0, done.stderr[-2000:]
    assert calls == 3 and refused == [], refused
    assert "Failed to fetch" not in done.stderr
