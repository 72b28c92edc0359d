"""The Python examples of docs/env.md run as written (headless)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

DOC = Path(__file__).resolve().parents[2] / "docs" / "env.md"
BLOCKS = re.findall(r"```python\n(.*?)```", DOC.read_text(), re.S)


def test_the_doc_has_examples():
    assert len(BLOCKS) >= 3


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_doc_example_runs(index):
    namespace: dict = {}
    code = BLOCKS[index]  # each block is self-contained
    exec(compile(code, f"docs/env.md[{index}]", "exec"), namespace)
    for value in namespace.values():  # close what the example opened
        close = getattr(value, "close", None)
        if callable(close) and hasattr(value, "step") and not isinstance(value, type):
            close()
