"""The error hierarchy of mbs-jitter: bad input, a failed run, and everything else (a bug).

Two roots here, and the input roots of the packages below:

* :class:`InputError` (a ``ValueError``): the root of every error of :mod:`mbs_jitter` that
  means *the input is wrong* -- a scenario file, a table, an option, a data file, a campaign
  store, a model built from them. Each module's own type subclasses it (``ScenarioError``,
  ``ModelError``, ``OptionError``, ``SadmConfigError``, ``BudgetInputError``, ...). The packages
  below cannot import this module, so each has its own root, counted as an input error here:
  :class:`structures.errors.StructuresInputError`, :class:`nastran_io.errors.NastranError` and
  :class:`mbs_io.errors.PathError` (an output path that cannot be written, an input path that is
  not a readable file). :data:`INPUT_ERRORS` is the tuple of the four; ``except INPUT_ERRORS``
  catches every input error of the project.
* :class:`SimulationError` (a ``RuntimeError``): a run that failed on valid input -- the SADM
  kernel diverged, a Newton iteration of the Exudyn model did not converge, a budget that came
  out non-finite. It is not a ``ValueError``: code that catches ``ValueError`` to mean "bad
  input" does not catch it.

:class:`mbs_jitter.parallel.ParallelError` (a ``RuntimeError``) is the third kind: the machine
could not run the work (a cluster that does not start, workers lost). Anything else raised is
a bug: the command line prints its traceback and exits with status 1 (``cli/_common.run_job``).

Why a tuple and not one class for the four input roots: the lower packages must not import
:mod:`mbs_jitter`, so their roots cannot subclass :class:`InputError`, and registering them as
virtual subclasses (``ABCMeta.register``) would satisfy ``issubclass`` but not ``except``,
which matches on the real base classes only.
"""

from __future__ import annotations

from mbs_io.errors import PathError
from nastran_io.errors import NastranError
from structures.errors import StructuresInputError
from structures.hybrid import HybridModelError

__all__ = ["InputError", "ModelError", "ScenarioError", "SimulationError", "INPUT_ERRORS",
           "StructuresInputError", "NastranError", "PathError", "HybridModelError"]


class InputError(ValueError):
    """Bad input to mbs-jitter: the message names the file, key, option or object, the value and what is allowed."""


class ModelError(InputError):
    """An invalid spacecraft model: names the object, the field and the value."""


class ScenarioError(InputError):
    """An invalid scenario file: names the file, the key and, where known, the line."""


class SimulationError(RuntimeError):
    """A run that failed on valid input: diverged, or its solver did not converge (names when and what)."""


#: every input error of the project: mbs_jitter's root and the roots of structures, nastran_io and mbs_io
INPUT_ERRORS: tuple[type[ValueError], ...] = (InputError, StructuresInputError, NastranError, PathError)
