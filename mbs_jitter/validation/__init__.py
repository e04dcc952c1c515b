"""Verification cases of the tool: each compares the tool's figure with an independent reference.

``mbs-jitter validate`` (:mod:`mbs_jitter.jobs.validate`) runs them and writes one report. The
areas (:data:`mbs_jitter.validation.cases.AREAS`): the paper's findings from the calibration
record; finite elements against closed forms (Blevins' beam, Leissa's plate); the SDT-style model
against the independent hybrid-coordinate assembly; the LFT against the direct model over the
tilt; mu bounds against brute force; the Nastran reader against the printed values of the real
runs shipped; the Exudyn mesh path against the linear model; the drive's lines, the wheels'
lines and nutation, the mirror's margins against their closed forms and definitions.

A row (:class:`~mbs_jitter.validation.rows.Row`) says what is compared, the two figures with
their unit, the tolerance, the verdict and the test of the project that holds the same
comparison. The package sits beside :mod:`mbs_jitter.campaign`: it uses the capabilities and is
used by the jobs only.
"""

from mbs_jitter.validation.cases import AREAS, Case
from mbs_jitter.validation.rows import FAILING, STATUSES, Row

__all__ = ["AREAS", "Case", "Row", "STATUSES", "FAILING"]
