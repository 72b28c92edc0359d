"""The public face is the contract: what code outside a package (another package, the
benchmarks, the examples) imports from it is in that package's ``__all__`` (a name, or a
public submodule whose ``__all__`` has the name)."""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("planners", "warehouses", "mlb_nav_env")
CALLERS = (*PACKAGES, "benchmarks", "examples")


def _imports(path: Path):
    """(package, submodule path or "", name) of each ``from <package>... import name``."""
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            top, _, sub = node.module.partition(".")
            if top in PACKAGES:
                for alias in node.names:
                    yield node.lineno, top, sub, alias.name


def _violations():
    out = []
    for caller in CALLERS:
        for path in sorted((ROOT / caller).rglob("*.py")):
            for line, top, sub, name in _imports(path):
                if top == caller:
                    continue  # inside the package: anything goes
                package = importlib.import_module(top)
                where = f"{path.relative_to(ROOT)}:{line}"
                if not sub:
                    if name not in package.__all__:
                        out.append(f"{where}: {top}.{name} is not in {top}.__all__")
                    continue
                first = sub.split(".")[0]
                if first not in package.__all__:
                    out.append(f"{where}: {top}.{sub} is not a public submodule of {top}")
                    continue
                module = importlib.import_module(f"{top}.{sub}")
                if name not in getattr(module, "__all__", ()):
                    out.append(f"{where}: {name} is not in {top}.{sub}.__all__")
    return out


def test_callers_outside_a_package_use_only_its_public_face():
    assert _violations() == []


@pytest.mark.parametrize("package", PACKAGES)
def test_every_name_of_all_exists(package):
    module = importlib.import_module(package)
    missing = [n for n in module.__all__ if not hasattr(module, n)
               and importlib.util.find_spec(f"{package}.{n}") is None]
    assert missing == []
