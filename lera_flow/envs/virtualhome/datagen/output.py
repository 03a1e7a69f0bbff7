"""Writing a generated data file, or checking that the shipped one is what the generator writes.

Both VirtualHome generators (``chaos`` for the ChaOS suite, ``eai_variants`` for the EAI
variants) end with ``write_or_check``: ``--check`` compares bytes and writes nothing.
"""

from __future__ import annotations

from pathlib import Path


def write_or_check(data: bytes, out: Path, *, check: bool) -> int:
    """Exit code: with ``check``, 0 if ``out`` holds exactly ``data`` (1 if not); else write it."""
    if check:
        same = out.is_file() and out.read_bytes() == data
        print(f"{out}: {'identical' if same else 'DIFFERS'}")
        return 0 if same else 1
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_bytes(data)
    print(f"wrote {out} ({len(data)} bytes)")
    return 0
