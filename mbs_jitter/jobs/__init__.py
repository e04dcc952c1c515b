"""The jobs: one function per capability between the library and the command line.

A job takes validated objects (a :class:`mbs_jitter.scenario.Scenario`, an options
dataclass that checks its own bounds) and returns a frozen result (a
:class:`~mbs_jitter.jobs._base.JobResult` with ``to_dict()`` for JSON and the report). It
never reads a path the caller has already parsed and never prints; the command line
(:mod:`mbs_jitter.cli`) parses, calls one job and formats.

The files a command writes (figures, tables, pages) are written by the job, through its
package's writer (e.g. :func:`mbs_jitter.budget.report.write_report`,
:func:`mbs_jitter.sadm.report.write_report`), never by the command line.

Modules (one per capability; imported only by the command that needs it)
-------------------------------------------------------------------------
_base       frozen results with ``to_dict()``, option checks and their errors
model       the linear spacecraft model (mass properties, frequencies, signals; Fig. 4)
structure   one appendage's finite-element model and its cantilever modal model
nastran     what a Nastran run holds, and its cantilever hybrid model at a grid
sadm        the drive mechanism on its rigid load (Fig. 8-10)
budget      the micro-step sweep in closed loop, the mirror case, the frequency check, the report
calibrate   assumed values searched, within stated ranges, for the paper's findings
fsm         the mirror's PI designs and the corrected pointing; identification
lft         one LFT over every tilt and the uncertain parameters, its robustness verdict
hifi        the Exudyn model against the linear model, and a nonlinear run with the SADM
campaign    Monte Carlo / Latin hypercube / grid campaigns of the budget on Dask
view        the 3D scene a request asks for
sources     the per-source budget and the wheel-speed sweep (the commands ``sources`` and ``wheels``)
demo        the main job on the built-in reference case (``make demo``)
validate    the verification cases of :mod:`mbs_jitter.validation` and their report
"""
