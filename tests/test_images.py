"""Images from outside are decoded and verified; every bad one is a clear ``ImageError``."""

from __future__ import annotations

import io
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from PIL import Image as PILImage

from lera_flow.errors import ImageError
from lera_flow.images import decode_image, read_image_file

FOLDER = Path(__file__).resolve().parent / "bad_inputs" / "images"
CASES = yaml.safe_load((FOLDER / "manifest.yaml").read_text())


@pytest.mark.parametrize("case", CASES, ids=lambda c: c["file"])
def test_shipped_images_pass_or_fail_as_the_manifest_says(case: dict) -> None:
    path = FOLDER / case["file"]
    if case.get("ok"):
        image = read_image_file(path)
        with PILImage.open(io.BytesIO(image.png)) as decoded:
            assert decoded.format == "PNG" and decoded.size == (32, 24)
        return
    with pytest.raises(ImageError) as info:
        read_image_file(path)
    for fragment in case["message"]:
        assert fragment in str(info.value)
    assert case["file"] in str(info.value)  # the error names the file


def test_a_pixel_limit_below_pillows_own_is_enforced_from_the_header() -> None:
    buf = io.BytesIO()
    PILImage.new("RGB", (300, 300)).save(buf, "PNG")
    decode_image(buf.getvalue(), max_pixels=300 * 300)
    with pytest.raises(ImageError, match="300x300 pixels"):
        decode_image(buf.getvalue(), max_pixels=300 * 299)


def test_jpeg_is_accepted_and_sent_as_png() -> None:
    image = read_image_file(FOLDER / "good.jpg")
    assert image.png.startswith(b"\x89PNG")


@pytest.mark.parametrize("kind", ["directory", "fifo", "device-symlink", "missing"])
def test_a_path_that_is_not_an_image_file_says_what_it_is(tmp_path: Path, kind: str) -> None:
    path = tmp_path / "frame.png"
    expected = {"directory": "is a directory", "fifo": "is a FIFO", "device-symlink": "is a character device",
                "missing": "not found"}[kind]
    if kind == "directory":
        path.mkdir()
    elif kind == "fifo":
        os.mkfifo(path)  # opening it would block forever: it must be refused from stat
    elif kind == "device-symlink":
        path.symlink_to("/dev/zero")
    with pytest.raises(ImageError, match=expected):
        read_image_file(path)


def test_the_replan_command_refuses_a_damaged_image_in_one_line(tmp_path: Path) -> None:
    done = subprocess.run(
        [sys.executable, "-m", "lera_flow", "replan", "--instruction", "x", "--plan", "done()",
         "--image", str(FOLDER / "truncated.png"), "--cache-mode", "off",
         "--hints", str(Path(__file__).resolve().parents[1] / "docs" / "examples" / "hints.json")],
        capture_output=True, text=True, timeout=60, cwd=tmp_path,
    )
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert done.stderr.strip().splitlines()[-1].startswith("lera-flow replan: error: image ")
