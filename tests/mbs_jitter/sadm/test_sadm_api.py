"""Design rules of mbs_jitter.sadm: documented public API, a kernel module free of
configuration and plotting imports, matplotlib imported lazily."""

import ast
import importlib
import subprocess
import sys
from pathlib import Path

import pytest
from api_docs import undocumented

MODULES = [
    "mbs_jitter.sadm",
    "mbs_jitter._kernels.sadm",
    "mbs_jitter.config.sadm",
    "mbs_jitter.sadm.simulate",
    "mbs_jitter.sadm.cosim",
    "mbs_jitter.sadm.spectra",
    "mbs_jitter.sadm.study",
    "mbs_jitter.sadm.plots",
    "mbs_jitter.jobs.sadm",
    "mbs_jitter.cli.sadm",
]


@pytest.mark.parametrize("name", MODULES)
def test_public_names_documented(name):
    missing = undocumented(name)
    assert not missing, f"{name}: undocumented {missing}"


def _imports(path: Path) -> set[str]:
    tops: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            tops |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0:
            tops.add(node.module.split(".")[0])
    return tops


def test_kernel_imports_numpy_and_numba_only():
    # the boundary of fast code (docs/architecture.md): no plotting, engine or configuration imports
    path = Path(importlib.import_module("mbs_jitter._kernels.sadm").__file__)
    assert _imports(path) <= {"__future__", "math", "typing", "numpy", "numba"}


def test_matplotlib_is_not_imported_by_the_compute_modules():
    code = "import sys, mbs_jitter.sadm, mbs_jitter.sadm.plots, mbs_jitter.jobs.sadm; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
