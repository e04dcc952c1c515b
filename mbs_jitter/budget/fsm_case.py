"""The mirror loop (:mod:`mbs_jitter.fsm`) applied to a budget case's line of sight (paper section 4.3).

One PI design per camera delay (:func:`mbs_jitter.fsm.design.synthesize_pi_per_delay`), the loop
simulated with its exact delay line on the line of sight (hub attitude about x_b and y_b at every
structure step), switched on at ``switch_on_s``; APE and RPE of the corrected line of sight after
``switch_on_s + loop_settle_s``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Mapping

import numpy as np

from mbs_jitter.fsm.design import PiDesign, synthesize_pi_per_delay
from mbs_jitter.fsm.loop import FsmLoopResult, simulate_fsm_loop
from mbs_jitter.fsm.model import FsmParameters, identified_parameters
from mbs_jitter.pointing import PointingMetrics, metric_histories, pointing_metrics

__all__ = ["CorrectedCase", "correct_line_of_sight", "LOOP_SETTLE_S"]

#: time after switch-on before the corrected statistics start, s (the loop's own transient)
LOOP_SETTLE_S = 10.0


@dataclass(frozen=True)
class CorrectedCase:
    """The corrected line of sight of one design.

    Attributes
    ----------
    design : the PI design (gains, margins).
    loop : the simulated loop (histories of the open and corrected line of sight).
    metrics : APE/MPE/RPE of the corrected line of sight (axes x, y).
    metrics_open : the same of the uncorrected line of sight over the same samples.
    requirements : ``ape_rad`` and ``rpe_rad``.
    assumptions : read-only mapping.
    """

    design: PiDesign
    loop: FsmLoopResult
    metrics: PointingMetrics
    metrics_open: PointingMetrics
    requirements: Mapping[str, float]
    assumptions: Mapping[str, object]

    def __post_init__(self) -> None:
        object.__setattr__(self, "requirements", MappingProxyType(dict(self.requirements)))
        object.__setattr__(self, "assumptions", MappingProxyType(dict(self.assumptions)))

    def as_dict(self) -> dict:
        """The design row of ``mbs-jitter fsm`` with the corrected pointing figures."""
        rpe = self.metrics.rpe.max_rad()
        ape = self.metrics.ape.max_rad()
        return {
            **self.design.as_dict(),
            "rpe_max_rad": rpe,
            "ape_max_rad": ape,
            "rpe_ok": all(v <= self.requirements["rpe_rad"] for v in rpe.values()),
            "ape_ok": all(v <= self.requirements["ape_rad"] for v in ape.values()),
            "rpe_open_max_rad": self.metrics_open.rpe.max_rad(),
        }

    def histories(self, window_s: float, convention: str):
        """APE/RPE histories of the corrected and uncorrected line of sight (``metric_histories``)."""
        settle = self.metrics.assumptions.settle_s
        return (metric_histories(self.loop.t_s, self.loop.los_rad, window_s=window_s, settle_s=settle,
                                 convention=convention, axes=self.loop.axes),
                metric_histories(self.loop.t_s, self.loop.los_open_rad, window_s=window_s, settle_s=settle,
                                 convention=convention, axes=self.loop.axes))


def correct_line_of_sight(
    t_s,
    att_rad,
    delays_s: Sequence[float],
    *,
    ape_requirement_rad: float,
    rpe_requirement_rad: float,
    window_s: float = 0.1,
    convention: str = "centred",
    switch_on_s: float = 100.0,
    loop_settle_s: float = LOOP_SETTLE_S,
    mirror: FsmParameters | None = None,
    designs: Sequence[PiDesign] | None = None,
) -> tuple[CorrectedCase, ...]:
    """Design the PI per delay and apply the loop to the line of sight ``att_rad[:, :2]`` (x, y).

    Parameters
    ----------
    t_s : (n,) uniform times of the line of sight, s.
    att_rad : (n, 2 or 3) hub attitude, rad (the first two columns are the line of sight).
    delays_s : CCD delays, s (whole multiples of the time step).
    ape_requirement_rad, rpe_requirement_rad : requirements, rad.
    window_s, convention : metric window and convention.
    switch_on_s : mirror switched on, s; loop_settle_s : statistics start this long after, s.
    mirror : mirror parameters (default: identified, Eq. 17).
    designs : PI designs made before (then ``delays_s`` and ``mirror`` are not used).
    """
    params = mirror or identified_parameters()
    t = np.asarray(t_s, float)
    los = np.asarray(att_rad, float)[:, :2]
    settle = switch_on_s + loop_settle_s - t[0]
    out = []
    if designs is None:
        designs = synthesize_pi_per_delay(params, list(delays_s))
    for design in designs:
        res = simulate_fsm_loop(design.loop, t, los, switch_on_s=switch_on_s, axes=("x", "y"))
        m = pointing_metrics(res.t_s, res.los_rad, window_s=window_s, settle_s=settle, convention=convention,
                             axes=("x", "y"))
        m0 = pointing_metrics(res.t_s, res.los_open_rad, window_s=window_s, settle_s=settle, convention=convention,
                              axes=("x", "y"))
        out.append(CorrectedCase(
            design=design, loop=res, metrics=m, metrics_open=m0,
            requirements={"ape_rad": ape_requirement_rad, "rpe_rad": rpe_requirement_rad},
            assumptions={"switch_on_s": switch_on_s, "statistics_from_s": switch_on_s + loop_settle_s,
                         "loop": design.loop.assumptions(), "line_of_sight": "hub attitude x_b, y_b",
                         "delay": "exact delay line at the loop step"},
        ))
    return tuple(out)
