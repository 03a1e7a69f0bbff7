"""Hostile templates stop within the render bounds with a ``TemplateError``; real ones pass."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from lera_flow.errors import TemplateError
from lera_flow.stages.loader import load_stage_spec
from lera_flow.stages.render import render_reask, render_stage
from lera_flow.stages.sandbox import MAX_LOOP_STEPS, MAX_RENDER_CHARS

HOSTILE = {
    "nested-range": "{% for i in range(100000) %}{% for j in range(100000) %}{% endfor %}{% endfor %}",
    "nested-string-loops": "{% for a in 'x' * 90000 %}{% for b in 'y' * 90000 %}{% endfor %}{% endfor %}",
    "join-bomb": "{{ ('x' * 1000000) | join('y' * 1000000) }}",
    "string-product": "{{ 'x' * 100000000 }}",
    "list-product": "{{ ([1] * 10000) * 10000 }}",
    "power": "{{ 2 ** 1000000000 }}",
    "power-chain": "{{ ((10 ** 200) ** 200) ** 200 }}",
    "method-amplifier": "{{ 'x'.center(1000000000) }}",
    "filter-amplifier": "{{ 'x' | center(1000000000) }}",
    "replace-amplifier": "{{ ('a' * 100000) | replace('a', 'b' * 100000) }}",
    "output-flood": "{% for i in range(100000) %}{{ 'z' * 100 }}{% endfor %}",
}


def spec_with(tmp_path: Path, body: str, reask: str | None = None):  # type: ignore[no-untyped-def]
    (tmp_path / "t.j2").write_text("{% block user %}\n{{ instruction }}\n" + body + "\n{% endblock %}\n")
    extra = f"reask_template: {reask!r}\n" if reask else ""
    (tmp_path / "t.yaml").write_text(
        "name: t\ninputs:\n  instruction: {kind: text}\noutput: plan\ntemplate: t.j2\n" + extra
    )
    return load_stage_spec(str(tmp_path / "t.yaml"))


@pytest.mark.parametrize("body", HOSTILE.values(), ids=HOSTILE.keys())
def test_hostile_template_is_stopped_with_a_template_error(tmp_path: Path, body: str) -> None:
    spec = spec_with(tmp_path, body)
    with pytest.raises(TemplateError, match="render stopped"):
        render_stage(spec, {"instruction": "go"})


def test_the_bounds_hold_in_a_subprocess_with_limited_memory_and_time(tmp_path: Path) -> None:
    """All hostile bodies together, under 1 GiB of address space and a 60 s timeout."""
    spec_with(tmp_path, "")
    program = f"""
import resource, sys
resource.setrlimit(resource.RLIMIT_AS, (1 << 30, 1 << 30))
from pathlib import Path
from lera_flow.errors import TemplateError
from lera_flow.stages.loader import load_stage_spec
from lera_flow.stages.render import render_stage
stopped = 0
for i, body in enumerate({list(HOSTILE.values())!r}):
    folder = Path(sys.argv[1]) / str(i)
    folder.mkdir()
    (folder / "t.j2").write_text("{{% block user %}}" + body + "{{% endblock %}}")
    (folder / "t.yaml").write_text("name: t\\ninputs: {{}}\\noutput: text\\ntemplate: t.j2\\n")
    try:
        render_stage(load_stage_spec(str(folder / "t.yaml")), {{}})
    except TemplateError:
        stopped += 1
print(stopped)
"""
    done = subprocess.run([sys.executable, "-c", program, str(tmp_path)], capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 0, done.stderr[-2000:]
    assert int(done.stdout.strip()) == len(HOSTILE)


def test_ordinary_loops_and_products_still_render(tmp_path: Path) -> None:
    body = "{% for i in range(50) %}{{ i }},{% endfor %}{{ '-' * 20 }}{{ 2 ** 10 }}{{ ['a','b'] | join(', ') }}"
    (message,) = render_stage(spec_with(tmp_path, body), {"instruction": "go"})
    assert "49," in message.text and "-" * 20 in message.text and "1024" in message.text and "a, b" in message.text


def test_limits_are_generous_for_real_prompts() -> None:
    assert MAX_RENDER_CHARS >= 200_000 and MAX_LOOP_STEPS >= 10_000


def test_a_hostile_reask_template_is_stopped_too(tmp_path: Path) -> None:
    spec = spec_with(tmp_path, "", reask="{% for i in range(100000) %}{% for j in range(100000) %}{% endfor %}{% endfor %}")
    with pytest.raises(TemplateError, match="reask_template failed"):
        render_reask(spec, "bad plan", "previous answer")
