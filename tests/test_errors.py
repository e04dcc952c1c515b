"""The error hierarchy (mbs_jitter/errors.py, docs/architecture.md "Errors").

Every exception class the four packages define sits under one of the roots: an input error
(:data:`mbs_jitter.errors.INPUT_ERRORS`: ``InputError`` and the roots of ``structures``,
``nastran_io`` and ``mbs_io``), a :class:`~mbs_jitter.errors.SimulationError`, or a
:class:`~mbs_jitter.parallel.ParallelError`. The command line reports the first two in one line
(exit 2) and lets anything else through as a bug (exit 1, ``tests/mbs_jitter/test_cli_errors.py``).
"""

from __future__ import annotations

import ast
import importlib
import importlib.util
import inspect
import pkgutil
from pathlib import Path

import pytest

from mbs_io.errors import PathError
from mbs_jitter.errors import INPUT_ERRORS, InputError, SimulationError
from mbs_jitter.parallel import ParallelError
from nastran_io.errors import NastranError
from structures.errors import StructuresInputError

PACKAGES = ("mbs_io", "nastran_io", "structures", "mbs_jitter")
ROOTS = INPUT_ERRORS + (SimulationError, ParallelError)


def _modules() -> tuple[list, dict[str, str]]:
    """Every module of the four packages (``__main__`` aside: it runs the command line), and those that
    cannot be imported here for want of an optional third-party package (name -> the missing package)."""
    mods, missing = [], {}
    for pkg in PACKAGES:
        root = importlib.import_module(pkg)
        mods.append(root)
        for info in pkgutil.walk_packages(root.__path__, pkg + "."):
            if info.name.rsplit(".", 1)[-1] == "__main__":
                continue
            try:
                mods.append(importlib.import_module(info.name))
            except ModuleNotFoundError as exc:
                if (exc.name or "").split(".")[0] in PACKAGES:
                    raise
                missing[info.name] = exc.name
    return mods, missing


MODULES, MISSING = _modules()


def _defined_errors() -> dict[str, type]:
    """``module.Class`` -> class, for every exception class (warnings aside) defined in the packages."""
    out = {}
    for m in MODULES:
        for name, obj in vars(m).items():
            if (inspect.isclass(obj) and issubclass(obj, BaseException) and not issubclass(obj, Warning)
                    and obj.__module__ == m.__name__):
                out[f"{m.__name__}.{name}"] = obj
    return out


ERRORS = _defined_errors()


def test_the_walk_finds_the_errors():
    # the module roots and a class of every package: the walk reaches each of them
    for name in ("mbs_jitter.errors.InputError", "mbs_jitter.errors.SimulationError",
                 "mbs_jitter.jobs._base.OptionError", "mbs_jitter.sadm.simulate.SadmDivergenceError", "structures.errors.StructuresInputError",
                 "structures.beam.BeamError", "nastran_io.errors.NastranParseError", "mbs_io.errors.PathError",
                 "mbs_io.OutputPathError", "mbs_jitter.parallel.ParallelError"):
        assert name in ERRORS, name
    assert len(ERRORS) >= 30


@pytest.mark.parametrize("name", sorted(ERRORS))
def test_every_error_class_is_under_a_root(name):
    cls = ERRORS[name]
    assert issubclass(cls, ROOTS), f"{name} ({[b.__name__ for b in cls.__mro__[1:]]}) is under none of " \
                                   f"{[r.__name__ for r in ROOTS]}"


def test_input_errors_are_value_errors_and_simulation_errors_are_not():
    # callers (and tests) catch ValueError for bad input; a failed run must not look like one
    for name, cls in ERRORS.items():
        if issubclass(cls, INPUT_ERRORS):
            assert issubclass(cls, ValueError), name
            assert not issubclass(cls, (SimulationError, ParallelError)), name
    assert not issubclass(SimulationError, ValueError) and issubclass(SimulationError, RuntimeError)
    assert set(INPUT_ERRORS) == {InputError, StructuresInputError, NastranError, PathError}


def test_each_package_has_its_own_root():
    by_package = {"structures": StructuresInputError, "nastran_io": NastranError, "mbs_io": PathError}
    for name, cls in ERRORS.items():
        package = name.split(".")[0]
        if package in by_package and cls is not by_package[package]:
            assert issubclass(cls, by_package[package]), f"{name} is not under {by_package[package].__name__}"
        if package == "mbs_jitter" and issubclass(cls, ValueError):
            assert issubclass(cls, InputError), name


def test_modules_not_imported_here_define_their_errors_under_a_known_class():
    # a module needing an optional package absent here is read instead: its classes named like
    # errors derive from a class of the hierarchy by name
    known = {c.__name__ for c in ERRORS.values()} | {r.__name__ for r in ROOTS}
    for module in MISSING:
        spec = importlib.util.find_spec(module)
        tree = ast.parse(Path(spec.origin).read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.ClassDef) and node.name.endswith(("Error", "Exception")):
                bases = {b.id if isinstance(b, ast.Name) else getattr(b, "attr", "") for b in node.bases}
                assert bases & known, f"{module}.{node.name} derives from {sorted(bases)}"


def test_virtual_subclasses_would_not_be_caught():
    # why INPUT_ERRORS is a tuple: `except` matches the real bases, not ABCMeta.register
    import abc

    class Root(ValueError, metaclass=abc.ABCMeta):
        pass

    class Lower(ValueError):
        pass

    Root.register(Lower)
    assert issubclass(Lower, Root)
    with pytest.raises(Lower):
        try:
            raise Lower("x")
        except Root:
            pass
