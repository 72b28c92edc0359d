"""Writing files without leaving half-written ones (private)."""

from __future__ import annotations

import os
import tempfile
import threading
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO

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
