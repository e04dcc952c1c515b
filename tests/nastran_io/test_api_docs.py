"""Every public name of nastran_io (and structures.nastran) carries a docstring, and
nastran_io imports nothing but numpy, the standard library and mbs_io (the project's I/O
layer, for atomic writes; its design rule)."""

import ast
import importlib
import sys
from pathlib import Path

import pytest
from api_docs import undocumented

MODULES = ["nastran_io.errors", "nastran_io.fields", "nastran_io.cards", "nastran_io.bdf",
           "nastran_io.punch", "nastran_io.results", "nastran_io.f06", "nastran_io.f06.eigenvalues", "nastran_io.f06.eigenvectors",
           "nastran_io.f06.weight", "nastran_io.f06.meffmass", "nastran_io.f06.echoes", "nastran_io.modal",
           "nastran_io.units", "nastran_io.synthetic", "structures.nastran"]


@pytest.mark.parametrize("name", MODULES)
def test_public_names_documented(name):
    missing = undocumented(name)
    assert not missing, f"{name}: undocumented {missing}"


def test_nastran_io_depends_on_numpy_and_mbs_io_only():
    root = Path(importlib.import_module("nastran_io").__file__).parent
    allowed = set(sys.stdlib_module_names) | {"numpy", "nastran_io", "mbs_io"}
    for path in root.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                tops = [a.name.split(".")[0] for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                tops = [node.module.split(".")[0]]
            else:
                continue
            assert set(tops) <= allowed, f"{path.name} imports {tops}"
