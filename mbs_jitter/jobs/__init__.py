"""The jobs: one function per capability between the library and the command line.

A job takes validated objects (a :class:`mbs_jitter.scenario.Scenario`, an options
dataclass that checks its own bounds) and returns a frozen result (a
:class:`~mbs_jitter.jobs._base.JobResult` with ``to_dict()`` for JSON and the report). It
never reads a path the caller has already parsed and never prints; the command line
(:mod:`mbs_jitter.cli`) parses, calls one job and formats.

Modules (one per capability; imported only by the command that needs it):
``model``, ``structure``, ``nastran``, ``sadm``, ``budget``, ``calibrate``, ``fsm``,
``lft``, ``hifi``, ``campaign``, ``sources`` (the commands ``sources`` and ``wheels``), ``view``, ``demo``,
``validate``.
"""
