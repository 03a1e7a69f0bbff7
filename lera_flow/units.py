"""Numbers as people read them: byte sizes in kB/MB/GB, for the CLI and error messages."""

from __future__ import annotations


def human_bytes(count: int | float) -> str:
    """``1536`` -> ``'1.5 kB'``; decimal units (1 kB = 1000 bytes), as disk tools show them."""
    value = float(count)
    for unit in ("bytes", "kB", "MB", "GB", "TB"):
        if abs(value) < 1000 or unit == "TB":
            return f"{int(value)} bytes" if unit == "bytes" else f"{value:.1f} {unit}"
        value /= 1000
    raise AssertionError("unreachable")
