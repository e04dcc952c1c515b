"""The project's architecture rules (ARCHITECTURE.md in the design section of the README):
one direction of dependency between the packages, one adapter module per engine, and a
docstring on every module."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("mbs_jitter", "structures", "nastran_io")


def _modules():
    for pkg in PACKAGES:
        for path in sorted((ROOT / pkg).rglob("*.py")):
            yield path


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            out.add(node.module)
    return out


def _rel(path: Path) -> str:
    return path.relative_to(ROOT).as_posix()


def test_structures_and_nastran_io_never_import_mbs_jitter():
    bad = [(_rel(p), m) for p in _modules() if _rel(p).startswith(("structures/", "nastran_io/"))
           for m in _imports(p) if m.split(".")[0] == "mbs_jitter"]
    assert not bad, bad


def test_nastran_io_never_imports_structures():
    bad = [(_rel(p), m) for p in _modules() if _rel(p).startswith("nastran_io/")
           for m in _imports(p) if m.split(".")[0] == "structures"]
    assert not bad, bad


@pytest.mark.parametrize("engine,allowed", [
    ("exudyn", ("mbs_jitter/hifi/",)),
    ("meshcat", ("mbs_jitter/viewer/meshcat_adapter.py",)),
    ("ngsolve", ("structures/solid.py",)),
    ("netgen", ("structures/solid.py",)),
])
def test_one_adapter_per_engine(engine, allowed):
    users = sorted(_rel(p) for p in _modules() if any(m.split(".")[0] == engine for m in _imports(p)))
    assert users, f"no module imports {engine}: the rule would be vacuous"
    stray = [u for u in users if not u.startswith(allowed)]
    assert not stray, f"{engine} imported outside its adapter {allowed}: {stray}"


def test_every_module_has_a_docstring():
    missing = [_rel(p) for p in _modules()
               if p.stat().st_size and not ast.get_docstring(ast.parse(p.read_text(encoding="utf-8")))]
    assert not missing, missing
