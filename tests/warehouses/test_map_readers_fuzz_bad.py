"""A hypothesis fuzz of the map YAML and PGM readers in a subprocess under an
``RLIMIT_AS`` cap (issue 13): they may raise only MapFormatError, and stay within the cap
(an alias bomb or a 10^12-pixel header must be refused before memory is spent)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

LIMIT_MB = 1024  # address space of the fuzzing process (imports take about 370 MB)
EXAMPLES = 300


def test_map_readers_raise_only_map_format_errors_within_a_memory_cap() -> None:
    script = Path(__file__).with_name("map_reader_fuzz.py")
    root = Path(__file__).resolve().parents[2]
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1",
           "PYTHONPATH": os.pathsep.join([str(root), os.environ.get("PYTHONPATH", "")])}
    run = subprocess.run([sys.executable, str(script), str(LIMIT_MB), str(EXAMPLES)],
                         capture_output=True, text=True, env=env, timeout=300)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    assert "fuzz ok" in run.stdout
    ok = int(run.stdout.split("'ok': ")[1].split(",")[0])
    assert 0 < ok < EXAMPLES, run.stdout  # both the loading and the refusing paths ran
