"""Partial results files: what a long run has finished so far, so that it can resume.

A partial file is JSON lines: a header line ``{"header": ...}`` naming the settings the
results belong to, then one line per finished piece of work (an episode, a query, a
batch), appended and flushed as each arrives. An interrupted run leaves the file; run
again with ``--resume`` and the pieces in it are taken instead of run. A last line cut by
the interruption is dropped. ``mlb-nav eval``, ``mlb-nav bench`` and
``benchmarks.dynamic`` write one.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, TextIO

__all__ = ["open_partial", "read_partial", "write_lines"]


def _canonical(value: Any) -> str:
    # through JSON once: tuples and lists compare equal, as they are read back
    return json.dumps(json.loads(json.dumps(value)), sort_keys=True)


def read_partial(path: str | Path, header: Any, settings: str = "other settings"
                 ) -> list[dict[str, Any]]:
    """The records of the partial file at ``path`` (none when it is missing or empty).

    Raises
    ------
    ValueError
        When the file was written for another ``header`` (``settings`` names what differs
        in the message), e.g. other planners or env arguments.
    """
    path = Path(path)
    if not path.is_file():
        return []
    lines = path.read_text().splitlines()
    if not lines:
        return []
    try:
        theirs = json.loads(lines[0]).get("header")
    except (ValueError, AttributeError):
        theirs = None
    if _canonical(theirs) != _canonical(header):
        raise ValueError(f"--resume: {path.name} was written for {settings} "
                         f"({lines[0][:200]}); delete it or run without --resume")
    out = []
    for line in lines[1:]:
        try:
            out.append(json.loads(line))
        except ValueError:
            continue  # a line cut by the interruption
    return out


def write_lines(f: TextIO, records: list[dict[str, Any]]) -> None:
    """Append ``records`` (one JSON line each) and flush, so that a kill loses none."""
    f.write("".join(json.dumps(r) + "\n" for r in records))
    f.flush()


def open_partial(path: str | Path, header: Any, kept: list[dict[str, Any]]) -> TextIO:
    """The partial file, started afresh with ``header`` and the records ``kept`` (those
    taken from an earlier run); append more with :func:`write_lines`, then close it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    f = path.open("w")
    f.write(json.dumps({"header": header}) + "\n")
    write_lines(f, kept)
    return f
