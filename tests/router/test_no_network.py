"""A replan opens no connection but to its provider: litellm uses its bundled copies.

Run in a fresh interpreter (litellm fetches its remote files once per process, and
a provider's on its first call) with every socket refused except the provider fake's
own port; a refused attempt (a cost map, Anthropic's beta headers, any name lookup)
fails the test. One interpreter makes the three families' first replans in turn, so
litellm is imported once, not once per family.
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
FAMILIES = ("anthropic", "gemini", "openai")
GUARD = r"""
import json, socket, sys
allowed = None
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
results = {}
for family, port, argv in json.loads(sys.argv[1]):
    allowed, refused = ("127.0.0.1", int(port)), []
    code = main(argv)
    results[family] = {"code": code, "refused": refused}
print("RESULTS=" + json.dumps(results), file=sys.stderr)
"""


@pytest.fixture(scope="module")
def replans(tmp_path_factory: pytest.TempPathFactory) -> dict[str, dict[str, object]]:
    """Each family's first replan in one fresh interpreter: its exit code, the attempts
    refused and the requests its fake received."""
    tmp_path = tmp_path_factory.mktemp("no-network")
    frame = tmp_path / "frame.png"
    frame.write_bytes(PNG)
    plan = "locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'), done()"
    env = {k: v for k, v in os.environ.items() if not k.startswith("LITELLM_")}
    env.update(PYTHONPATH=str(ROOT), ANTHROPIC_API_KEY="sk-ant-test-0123456789", GEMINI_API_KEY="test-gemini-key",
               OPENAI_API_KEY="sk-test-0123456789")
    fakes = {family: ProviderFake(family, plan).__enter__() for family in FAMILIES}
    try:
        runs = [[family, fake.host.rpartition(":")[2], [
            "replan", "--instruction", "put the cyan block in the red bowl", "--image", str(frame), "--plan", plan,
            "--failed", "4", "--model", MODELS[family], "--api-base", fake.url, "--cache-mode", "off",
            "--objects", "cyan block,red bowl"]] for family, fake in fakes.items()]
        done = subprocess.run([sys.executable, "-c", GUARD, json.dumps(runs)], cwd=tmp_path, env=env,
                              capture_output=True, text=True, timeout=600)
        calls = {family: len(fake.requests) for family, fake in fakes.items()}
    finally:
        for fake in fakes.values():
            fake.__exit__(None, None, None)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "Failed to fetch" not in done.stderr
    results = json.loads(done.stderr.rpartition("RESULTS=")[2])
    return {family: {**results[family], "calls": calls[family]} for family in FAMILIES}


@pytest.mark.parametrize("family", FAMILIES)
def test_a_replan_connects_to_its_provider_only(family: str, replans: dict[str, dict[str, object]]) -> None:
    result = replans[family]
    assert result["code"] == 0, result
    assert result["calls"] == 3 and result["refused"] == [], result
