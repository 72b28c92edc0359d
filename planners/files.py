"""Writing files without leaving half-written ones: the project's one atomic writer
(planner tables, pictures, warehouse maps and previews all go through it).

>>> import os, tempfile
>>> p = write_atomic(Path(tempfile.mkdtemp()) / "a.txt", lambda fh: fh.write(b"hi"))
>>> p.read_bytes(), [n for n in os.listdir(p.parent)]
(b'hi', ['a.txt'])
"""

from __future__ import annotations

import os
import tempfile
import threading
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO

__all__ = ["write_atomic", "write_temp"]

_UMASK_LOCK = threading.Lock()


def _file_mode() -> int:
    """Mode a plain ``open(..., "w")`` would give a new file under the current umask."""
    with _UMASK_LOCK:
        mask = os.umask(0o022)
        os.umask(mask)
    return 0o666 & ~mask


def write_temp(target: Path, write: Callable[[BinaryIO], object]) -> Path:
    """Write through ``write(fh)`` to a temporary file beside ``target``; return its path.

    The caller renames it over ``target`` (``os.replace``) when everything is written.
    """
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, _file_mode())
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return Path(tmp)


def write_atomic(target: Path, write: Callable[[BinaryIO], object]) -> Path:
    """Write ``target`` through a temporary file and a rename; return ``target``."""
    tmp = write_temp(target, write)
    try:
        os.replace(tmp, target)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return target
