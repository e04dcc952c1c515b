"""Design rules of the high-fidelity package: one adapter for the engine, lazy plotting, documented API."""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]
#: the only module allowed to import exudyn (the adapter; pyproject.toml's import-linter contract says the same)
ENGINE_MODULES = {"mbs_jitter/hifi/exudyn_adapter.py"}


def _top_imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            out.add(node.module.split(".")[0])
    return out


def _module_level_imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    out = set()
    for node in tree.body:
        if isinstance(node, ast.Import):
            out |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            out.add(node.module.split(".")[0])
    return out


def test_exudyn_only_in_the_adapter():
    users = set()
    for pkg in ("mbs_jitter", "structures", "nastran_io"):
        for p in (ROOT / pkg).rglob("*.py"):
            if "exudyn" in _top_imports(p):
                users.add(str(p.relative_to(ROOT)))
    assert users == ENGINE_MODULES, users ^ ENGINE_MODULES


def test_matplotlib_imported_lazily():
    for p in (ROOT / "mbs_jitter" / "hifi").glob("*.py"):
        assert "matplotlib" not in _module_level_imports(p), p.name
    for p in (ROOT / "mbs_jitter" / "cli" / "hifi.py", ROOT / "mbs_jitter" / "jobs" / "hifi.py"):
        assert "matplotlib" not in _module_level_imports(p), p.name


def test_command_module_imports_only_the_toolkit():
    # mbs-jitter --help starts at once: the command module imports typer and the CLI helpers only
    mods = _module_level_imports(ROOT / "mbs_jitter" / "cli" / "hifi.py")
    assert mods <= {"__future__", "pathlib", "typing", "typer", "mbs_jitter"}, mods


def test_public_api_documented():
    for name in ("ffrf", "exudyn_adapter", "linearize", "simulate", "compare", "analysis", "io", "plots", "study",
                 "report"):
        mod = importlib.import_module(f"mbs_jitter.hifi.{name}")
        assert mod.__doc__ and len(mod.__doc__) > 40, name
        for sym in mod.__all__:
            obj = getattr(mod, sym)
            if callable(obj):
                assert obj.__doc__, f"{name}.{sym}"


def test_compiled_reads_import_no_engine():
    # the fast tier: numba functions on arrays, no engine, plotting or configuration imports
    mods = _top_imports(ROOT / "mbs_jitter" / "_kernels" / "hifi.py")
    assert mods <= {"__future__", "math", "numpy", "numba"}, mods
