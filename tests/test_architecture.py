"""The project's architecture rules (docs/architecture.md, the design section of the README).

The dependency rules (one direction between the packages, the layers inside mbs_jitter, no
library module importing the command line, one adapter module per engine) are an
import-linter contract in ``pyproject.toml``; :func:`test_import_linter_contract_is_kept`
runs it. The checks here are the ones it cannot express: the exact list of what a compiled
kernel may import, what a command module may import at module level (``mbs-jitter --help``
must not load the numerical libraries), that each engine adapter really is the module that
imports its engine (the contract would otherwise be vacuous), and a docstring on every module.
"""

from __future__ import annotations

import ast
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("mbs_jitter", "structures", "nastran_io", "mbs_io")

#: the compiled kernels: every module of the package mbs_jitter._kernels (pyproject.toml's kernel contract is on it)
KERNELS = tuple(sorted(p.relative_to(ROOT).as_posix() for p in (ROOT / "mbs_jitter" / "_kernels").glob("*.py")))
#: what a kernel may import: numpy, numba, math, other kernels; ``__future__`` and ``typing`` are language features
KERNEL_ALLOWED = {"__future__", "typing", "math", "numpy", "numba"}
#: what a command module may import at module level besides the standard library (all else inside the command):
#: the shared bounds (mbs_jitter.config.limits, standard library only) its help texts state
CLI_ALLOWED = {"typer", "mbs_jitter.cli._common", "mbs_jitter.config.limits"}


def _modules():
    for pkg in PACKAGES:
        for path in sorted((ROOT / pkg).rglob("*.py")):
            yield path


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _is_module(name: str) -> bool:
    base = ROOT.joinpath(*name.split("."))
    return base.with_suffix(".py").is_file() or (base / "__init__.py").is_file()


def _imports(path: Path, *, top_level_only: bool = False) -> set[str]:
    """Modules imported by ``path``; ``from a.b import c`` counts as ``a.b.c`` when that is a module of the project."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    nodes = tree.body if top_level_only else ast.walk(tree)
    out = set()
    for node in nodes:
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            for a in node.names:
                full = f"{node.module}.{a.name}"
                out.add(full if _is_module(full) else node.module)
    return out


def _rel(path: Path) -> str:
    return path.relative_to(ROOT).as_posix()


def test_import_linter_contract_is_kept():
    exe = Path(sys.executable).parent / "lint-imports"
    exe = str(exe) if exe.is_file() else shutil.which("lint-imports")
    if exe is None:
        pytest.skip("lint-imports (import-linter) is not installed: pip install import-linter")
    out = subprocess.run([exe], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stdout[-4000:] + out.stderr[-2000:]
    assert "0 broken" in out.stdout


@pytest.mark.parametrize("kernel", KERNELS)
def test_kernels_import_only_numpy_numba_math_and_other_kernels(kernel):
    kernel_modules = {_module_name(ROOT / k) for k in KERNELS}
    imported = _imports(ROOT / kernel)
    stray = sorted(m for m in imported if m.split(".")[0] not in KERNEL_ALLOWED and m not in kernel_modules)
    assert not stray, f"{kernel} imports {stray}: a kernel imports only {sorted(KERNEL_ALLOWED)} and other kernels"


def test_numba_is_imported_by_the_kernel_package_only():
    # the compiled tier is the package: a numba function elsewhere would escape the kernel contract
    users = {_rel(p) for p in _modules() if any(m.split(".")[0] == "numba" for m in _imports(p))}
    outside = sorted(users - set(KERNELS))
    assert not outside, f"{outside} import numba: compiled code belongs in mbs_jitter/_kernels/"
    not_compiled = sorted(set(KERNELS) - users - {"mbs_jitter/_kernels/__init__.py"})
    assert not not_compiled, f"{not_compiled} import no numba: the kernel package holds compiled code only"


def test_command_modules_import_nothing_heavy_at_module_level():
    commands = sorted((ROOT / "mbs_jitter" / "cli").glob("*.py"))
    assert len(commands) > 5, "the command line package is missing"
    bad = {}
    for path in commands:
        if path.name == "__init__.py":
            continue  # registers the commands: imports them (checked in a subprocess by test_cli_startup.py)
        stray = sorted(m for m in _imports(path, top_level_only=True)
                       if m not in CLI_ALLOWED and m.split(".")[0] not in sys.stdlib_module_names)
        if stray:
            bad[_rel(path)] = stray
    assert not bad, f"import these inside the command function: {bad}"


@pytest.mark.parametrize("engine,adapter", [
    ("exudyn", "mbs_jitter/hifi/exudyn_adapter.py"),
    ("meshcat", "mbs_jitter/viewer/meshcat_adapter.py"),
    ("ngsolve", "structures/solid.py"),
    ("netgen", "structures/solid.py"),
])
def test_each_engine_adapter_imports_its_engine(engine, adapter):
    # the contract forbids the engine everywhere but in its adapter; this makes sure the adapter is the one
    users = sorted(_rel(p) for p in _modules() if any(m.split(".")[0] == engine for m in _imports(p)))
    assert users == [adapter], f"{engine} is imported by {users}, expected exactly {adapter}"


def test_every_module_has_a_docstring():
    missing = [_rel(p) for p in _modules()
               if p.stat().st_size and not ast.get_docstring(ast.parse(p.read_text(encoding="utf-8")))]
    assert not missing, missing
