"""Writing lera-flow's own files: atomic replaces, one clear error per failure, no stray temporaries.

``write_atomic`` writes to a unique temporary file beside the target and
renames it into place, removing the temporary on any failure.
``storage_error`` turns an ``OSError`` into a ``StorageError`` that names the
path and says what to do (read-only, full disk, name too long, a file where a
folder should be). ``ensure_directory`` checks a folder lera-flow will write
before any work starts; ``remove_stale_temporaries`` sweeps what a killed run left.
"""

from __future__ import annotations

import errno
import os
import tempfile
from pathlib import Path

from lera_flow.errors import StorageError

TEMP_SUFFIX = ".tmp"
NAME_MAX = 255


def _current_umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


FILE_MODE = 0o666 & ~_current_umask()
"""What ``open()`` would give a new file (``mkstemp`` alone makes it private)."""


def storage_error(exc: OSError, path: str | os.PathLike[str], *, doing: str = "write") -> StorageError:
    """A ``StorageError`` for ``exc`` raised while trying to ``doing`` ``path``."""
    where = os.fspath(path)
    code = exc.errno
    if code in (errno.ENOSPC, errno.EDQUOT, errno.EFBIG):
        what = "no space left on the device" if code != errno.EFBIG else "the file size limit was reached"
        return StorageError(f"cannot {doing} {where}: {what}; free some space (or choose another folder) "
                            "and run again (a run continues with --resume)")
    if code in (errno.EROFS, errno.EACCES, errno.EPERM):
        return StorageError(f"cannot {doing} {where}: it is read-only or not permitted ({exc.strerror}); "
                            "choose a folder you can write")
    if code == errno.ENAMETOOLONG:
        longest = max((len(part) for part in Path(where).parts), default=0)
        return StorageError(f"cannot {doing} {where[:80]}...: a file name is {longest} characters; "
                            f"the limit is {NAME_MAX}")
    if code == errno.EISDIR:
        return StorageError(f"cannot {doing} {where}: it is a directory, not a file")
    if code == errno.ENOTDIR:
        return StorageError(f"cannot {doing} {where}: part of that path is a file, not a folder")
    if code == errno.ENOENT:
        return StorageError(f"cannot {doing} {where}: it does not exist")
    return StorageError(f"cannot {doing} {where}: {exc.strerror or exc}")


def write_atomic(path: str | os.PathLike[str], data: str | bytes, *, fsync: bool = False) -> None:
    """Replace ``path`` with ``data`` all at once; on failure nothing is left behind."""
    target = Path(path)
    payload = data.encode("utf-8") if isinstance(data, str) else data
    tmp: str | None = None
    try:
        if target.is_dir():
            raise StorageError(f"cannot write {target}: it is a directory, not a file")
        handle, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name[:100]}.", suffix=TEMP_SUFFIX)
        os.fchmod(handle, FILE_MODE)
        with os.fdopen(handle, "wb") as out:
            out.write(payload)
            if fsync:
                out.flush()
                os.fsync(out.fileno())
        os.replace(tmp, target)
        tmp = None
    except OSError as exc:
        raise storage_error(exc, target) from None
    finally:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except OSError:
                pass


def check_directory(path: str | os.PathLike[str], *, flag: str = "--out") -> Path:
    """Refuse, before any work, a ``path`` lera-flow could not make or write as a folder
    (it is a file, or it or its nearest existing parent is read-only); creates nothing."""
    folder = Path(path)
    try:
        if folder.exists() and not folder.is_dir():
            raise StorageError(f"{flag} {folder} is a file, not a folder; choose a folder")
        probe = folder
        while not probe.exists():
            probe = probe.parent
        if not probe.is_dir():
            raise StorageError(f"{flag} {folder}: {probe} is a file, not a folder")
        if not os.access(probe, os.W_OK | os.X_OK):
            raise StorageError(f"cannot write into {probe} ({flag} {folder}): it is read-only or not "
                               "permitted; choose a folder you can write")
    except OSError as exc:
        raise storage_error(exc, folder, doing="write into") from None
    return folder


def ensure_directory(path: str | os.PathLike[str], *, flag: str = "--out") -> Path:
    """``path`` as an existing folder lera-flow can write (created if missing)."""
    folder = check_directory(path, flag=flag)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise storage_error(exc, folder, doing="create") from None
    return folder


def remove_stale_temporaries(folder: str | os.PathLike[str]) -> int:
    """Delete the ``.*.tmp`` files a killed process left in ``folder`` (and its subfolders)."""
    removed = 0
    for leftover in Path(folder).rglob(f".*{TEMP_SUFFIX}"):
        try:
            leftover.unlink()
            removed += 1
        except OSError:
            pass
    return removed
