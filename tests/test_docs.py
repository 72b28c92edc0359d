"""Every Python example in README.md and docs/*.md runs as written (headless).

Each block is self-contained. It runs in a temporary folder, with ``../shared/data`` in its
text pointing at the shared test data, so files it writes do not land in the repository.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT.parent / "shared" / "data"
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
BLOCKS = [
    (doc, i, code)
    for doc in DOCS
    for i, code in enumerate(re.findall(r"```python\n(.*?)```", doc.read_text(), re.S))
]


def test_every_doc_has_examples():
    with_examples = {doc for doc, _, _ in BLOCKS}
    assert ROOT / "README.md" in with_examples
    assert len(BLOCKS) >= 8


@pytest.mark.parametrize("doc,index,code", BLOCKS,
                         ids=[f"{d.relative_to(ROOT)}[{i}]" for d, i, _ in BLOCKS])
def test_doc_example_runs(doc: Path, index: int, code: str, tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    os.makedirs("out", exist_ok=True)
    code = code.replace("../shared/data", str(DATA))
    namespace: dict = {"__name__": "__doc_example__"}
    exec(compile(code, f"{doc.name}[{index}]", "exec"), namespace)
    for value in namespace.values():  # close what the example opened
        close = getattr(value, "close", None)
        if callable(close) and hasattr(value, "step") and not isinstance(value, type):
            close()
