"""Images that come from outside (a file, a robot, an upload), decoded and verified.

``decode_image`` accepts PNG and JPEG bytes only after Pillow has decoded them
completely (a truncated file, a bad checksum or a mere signature is refused)
and only within ``MAX_PIXELS`` (a decompression bomb is refused from its
header, before any pixel is decoded). ``read_image_file`` says what a path is
when it is not a file. Frames lera-flow renders itself do not come through here.
"""

from __future__ import annotations

import io
import os
import stat
import warnings
from pathlib import Path

from lera_flow.errors import ImageError
from lera_flow.messages import Image
from lera_flow.units import human_bytes

MAX_PIXELS = 4096 * 4096
"""Largest image accepted (width x height); a camera frame is far smaller."""
MAX_BYTES = 32 * 1024 * 1024
"""Largest encoded image accepted."""
FORMATS = ("PNG", "JPEG")
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def decode_image(
    data: bytes, *, source: str = "the image", label: str = "camera frame", max_pixels: int = MAX_PIXELS
) -> Image:
    """A verified ``Image`` (PNG bytes; JPEG is converted) or an ``ImageError`` saying why not."""
    from PIL import Image as PILImage
    from PIL import UnidentifiedImageError

    if len(data) > MAX_BYTES:
        raise ImageError(f"{source} is {human_bytes(len(data))}; the limit is {human_bytes(MAX_BYTES)}")
    if not data:
        raise ImageError(f"{source} is empty")
    with warnings.catch_warnings():
        warnings.simplefilter("error", PILImage.DecompressionBombWarning)
        try:
            with PILImage.open(io.BytesIO(data)) as probe:
                kind, (width, height) = probe.format, probe.size
                if kind not in FORMATS:
                    raise ImageError(f"{source} is {kind or 'an unknown format'}; expected PNG or JPEG")
                if width * height > max_pixels:
                    raise ImageError(
                        f"{source} is {width}x{height} pixels ({width * height:,}); the limit is "
                        f"{max_pixels:,} pixels (a decompression bomb is refused before decoding)"
                    )
                probe.verify()  # checksums and chunk structure
            with PILImage.open(io.BytesIO(data)) as picture:
                picture.load()  # every pixel: a truncated file fails here
                if kind == "PNG":
                    return Image(png=bytes(data), label=label)
                out = io.BytesIO()
                picture.convert("RGB").save(out, format="PNG")
                return Image(png=out.getvalue(), label=label)
        except ImageError:
            raise
        except UnidentifiedImageError:
            raise ImageError(f"{source} is not an image (expected PNG or JPEG)") from None
        except (PILImage.DecompressionBombError, PILImage.DecompressionBombWarning) as exc:
            raise ImageError(f"{source} is refused as a decompression bomb: {exc}") from None
        except (OSError, SyntaxError, ValueError, EOFError) as exc:
            reason = str(exc) or type(exc).__name__
            raise ImageError(f"{source} is a damaged {kind_name(data)}: {reason}") from None


def kind_name(data: bytes) -> str:
    if data.startswith(PNG_SIGNATURE):
        return "PNG"
    if data.startswith(b"\xff\xd8"):
        return "JPEG"
    return "image"


def read_image_file(path: str | os.PathLike[str], *, label: str = "camera frame") -> Image:
    """The verified image in the file at ``path``; a path that is not a regular file says what it is."""
    from lera_flow.yaml_source import describe_file_kind

    target = Path(path)
    try:
        info = target.stat()
    except FileNotFoundError:
        raise ImageError(f"image file not found: {target}") from None
    except OSError as exc:
        raise ImageError(f"cannot read the image {target}: {exc.strerror or exc}") from None
    if not stat.S_ISREG(info.st_mode):
        raise ImageError(f"image {target} is {describe_file_kind(info.st_mode)}, not a file")
    if info.st_size > MAX_BYTES:
        raise ImageError(f"image {target} is {human_bytes(info.st_size)}; the limit is {human_bytes(MAX_BYTES)}")
    try:
        data = target.read_bytes()
    except OSError as exc:
        raise ImageError(f"cannot read the image {target}: {exc.strerror or exc}") from None
    return decode_image(data, source=f"image {target}", label=label)
