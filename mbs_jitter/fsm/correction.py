"""The mirror loop applied to a line of sight (paper section 4.3): the one way the project does it.

One PI design per camera delay (:func:`mbs_jitter.fsm.design.synthesize_pi_per_delay`) for the
camera given (model, frame rate, exposure; default the sampled camera of
:mod:`mbs_jitter.fsm.loop` at the paper's 10 frames/s), the loop simulated with its exact delay
line (and, for the sampled camera, its frames and the PI at the frame rate) on the line of sight (the first two columns of an attitude
history, about x_b and y_b), switched on at ``switch_on_s``; APE and RPE of the corrected line of
sight from ``switch_on_s + loop_settle_s`` on.

One policy for the switch-on time, used by the ``fsm`` job, the jitter budget's mirror case and the
high-fidelity run: the record must hold, after the switch-on, the loop's settling time plus at least
one RPE window (:func:`check_switch_on`); a switch-on time outside that range is refused with an
error naming the value and the allowed range, never moved silently.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from mbs_io import freeze_fields
from mbs_jitter.fsm.design import PiDesign, synthesize_pi_per_delay
from mbs_jitter.fsm.loop import DEFAULT_CAMERA_MODEL, DEFAULT_FRAME_RATE_HZ, FsmLoopResult, simulate_fsm_loop
from mbs_jitter.fsm.model import FsmParameterError, FsmParameters, identified_parameters
from mbs_jitter.pointing import DEFAULT_CONVENTION, PointingMetrics, metric_histories, pointing_metrics

__all__ = ["FsmCorrection", "SwitchOnError", "correct_line_of_sight", "check_switch_on", "switch_on_range_s",
           "LOOP_SETTLE_S"]

#: time after switch-on before the corrected statistics start, s (the loop's own transient)
LOOP_SETTLE_S = 10.0


class SwitchOnError(FsmParameterError):
    """A switch-on time that leaves too little record after it: names the value and the allowed range.

    Attributes
    ----------
    name : str
        the option or key as the user gives it (``--switch-on-s``, ``[budget] fsm_switch_on_s``).
    value_s : float
        the switch-on time given, s.
    low_s, high_s : float
        the allowed range, s.

    Parameters
    ----------
    name : str
        the option or key as the user gives it.
    value_s : float
        the switch-on time given, s.
    low_s, high_s : float
        the allowed range, s (``high_s < low_s``: no switch-on time fits).
    why : str
        what the range rests on, for the message.
    """

    def __init__(self, name: str, value_s: float, low_s: float, high_s: float, why: str):
        self.name, self.value_s, self.low_s, self.high_s = name, value_s, low_s, high_s
        if high_s < low_s:
            allowed = f"no switch-on time fits ({why})"
        else:
            allowed = f"must be in [{low_s:g}, {high_s:g}] s ({why})"
        super().__init__(f"{name} = {value_s:g} s: {allowed}")


def switch_on_range_s(t_start_s: float, t_end_s: float, *, window_s: float,
                      loop_settle_s: float = LOOP_SETTLE_S) -> tuple[float, float]:
    """The allowed switch-on times of a record ``[t_start_s, t_end_s]``, s.

    The loop is switched on within the record, and after it the record holds ``loop_settle_s``
    of settling and at least one RPE window ``window_s`` of statistics.

    Parameters
    ----------
    t_start_s, t_end_s : float
        the first and last time of the record, s.
    window_s : float
        the RPE window, s.
    loop_settle_s : float, optional
        the loop's settling time before the statistics start, s.

    Returns
    -------
    earliest, latest : float
        switch-on time, s (latest < earliest: the record is too short).
    """
    return float(t_start_s), float(t_end_s) - float(loop_settle_s) - float(window_s)


def check_switch_on(switch_on_s: float, t_start_s: float, t_end_s: float, *, window_s: float,
                    loop_settle_s: float = LOOP_SETTLE_S, name: str = "switch_on_s") -> float:
    """Refuse a switch-on time outside :func:`switch_on_range_s`; call it before any long work.

    Parameters
    ----------
    switch_on_s : float
        the switch-on time, s.
    t_start_s, t_end_s : float
        the first and last time of the record (or of the run to come), s.
    window_s : float
        the RPE window, s.
    loop_settle_s : float, optional
        the loop's settling time before the statistics start, s.
    name : str, optional
        the option or key named in the error.

    Returns
    -------
    float
        The switch-on time as a float, s.

    Raises
    ------
    SwitchOnError
        Naming ``name``, the value and the allowed range.
    """
    try:
        on = float(switch_on_s)
    except (TypeError, ValueError):
        raise FsmParameterError(f"{name} must be a number of seconds, got {switch_on_s!r}") from None
    lo, hi = switch_on_range_s(t_start_s, t_end_s, window_s=window_s, loop_settle_s=loop_settle_s)
    if not (math.isfinite(on) and lo <= on <= hi):
        why = (f"the record runs from {float(t_start_s):g} s to {float(t_end_s):g} s and must hold "
               f"{float(loop_settle_s):g} s of loop settling plus one RPE window of {float(window_s):g} s "
               "after the switch-on")
        raise SwitchOnError(name, on, lo, hi, why)
    return on


@dataclass(frozen=True)
class FsmCorrection:
    """The corrected line of sight of one design.

    Attributes
    ----------
    design : PiDesign
        the PI design (gains, margins).
    loop : FsmLoopResult
        the simulated loop (histories of the open and corrected line of sight).
    metrics : PointingMetrics
        APE/MPE/RPE of the corrected line of sight (axes x, y).
    metrics_open : PointingMetrics
        the same of the uncorrected line of sight over the same samples.
    requirements : Mapping[str, float]
        ``ape_rad`` and ``rpe_rad`` (read-only mapping).
    assumptions : Mapping[str, float | str | dict]
        read-only mapping.
    """

    design: PiDesign
    loop: FsmLoopResult
    metrics: PointingMetrics
    metrics_open: PointingMetrics
    requirements: Mapping[str, float]
    assumptions: Mapping[str, object]

    def __post_init__(self) -> None:
        freeze_fields(self, mappings=("requirements", "assumptions"))

    @property
    def rpe_max_rad(self) -> dict[str, float]:
        """Largest RPE of the corrected line of sight per axis (``x``, ``y``), rad."""
        return self.metrics.rpe.max_rad()

    @property
    def ape_max_rad(self) -> dict[str, float]:
        """Largest APE of the corrected line of sight per axis (``x``, ``y``), rad."""
        return self.metrics.ape.max_rad()

    @property
    def rpe_open_max_rad(self) -> dict[str, float]:
        """Largest RPE of the uncorrected line of sight over the same samples, per axis, rad."""
        return self.metrics_open.rpe.max_rad()

    @property
    def rpe_ok(self) -> bool:
        """True when the corrected RPE meets the requirement on both axes."""
        return all(v <= self.requirements["rpe_rad"] for v in self.rpe_max_rad.values())

    @property
    def ape_ok(self) -> bool:
        """True when the corrected APE meets the requirement on both axes."""
        return all(v <= self.requirements["ape_rad"] for v in self.ape_max_rad.values())

    def to_dict(self) -> dict[str, Any]:
        """The design row (:meth:`PiDesign.to_dict`) with the corrected pointing figures (JSON-ready).

        Returns
        -------
        dict[str, Any]
            the design's keys and ``rpe_max_rad``, ``ape_max_rad``, ``rpe_ok``, ``ape_ok``,
            ``rpe_open_max_rad``.
        """
        return {
            **self.design.to_dict(),
            "rpe_max_rad": self.rpe_max_rad,
            "ape_max_rad": self.ape_max_rad,
            "rpe_ok": self.rpe_ok,
            "ape_ok": self.ape_ok,
            "rpe_open_max_rad": self.rpe_open_max_rad,
        }

    def histories(self, window_s: float, convention: str = DEFAULT_CONVENTION):
        """APE/RPE histories of the corrected and uncorrected line of sight (``metric_histories``).

        Parameters
        ----------
        window_s : float
            the RPE window, s.
        convention : str, optional
            the RPE window convention.

        Returns
        -------
        corrected, uncorrected : MetricHistories
            the histories of each line of sight (:func:`mbs_jitter.pointing.metric_histories`).
        """
        settle = self.metrics.assumptions.settle_s
        return (metric_histories(self.loop.t_s, self.loop.los_rad, window_s=window_s, settle_s=settle,
                                 convention=convention, axes=self.loop.axes),
                metric_histories(self.loop.t_s, self.loop.los_open_rad, window_s=window_s, settle_s=settle,
                                 convention=convention, axes=self.loop.axes))


def correct_line_of_sight(
    t_s,
    att_rad,
    delays_s: Sequence[float] = (),
    *,
    ape_requirement_rad: float,
    rpe_requirement_rad: float,
    window_s: float = 0.1,
    convention: str = DEFAULT_CONVENTION,
    switch_on_s: float = 100.0,
    loop_settle_s: float = LOOP_SETTLE_S,
    mirror: FsmParameters | None = None,
    designs: Sequence[PiDesign] | None = None,
    switch_on_name: str = "switch_on_s",
    frame_rate_hz: float = DEFAULT_FRAME_RATE_HZ,
    camera_model: str = DEFAULT_CAMERA_MODEL,
    exposure_fraction: float = 1.0,
) -> tuple[FsmCorrection, ...]:
    """Design the PI per delay and apply the loop to the line of sight ``att_rad[:, :2]`` (x, y).

    Parameters
    ----------
    t_s : array_like, shape (n,)
        uniform times of the line of sight, s.
    att_rad : array_like, shape (n, 2 or 3)
        hub attitude, rad (the first two columns are the line of sight).
    delays_s : sequence of float, optional
        CCD delays, s (whole multiples of the time step).
    ape_requirement_rad, rpe_requirement_rad : float
        requirements, rad.
    window_s : float, optional
        metric window, s.
    convention : str, optional
        metric convention (default :data:`mbs_jitter.pointing.DEFAULT_CONVENTION`).
    switch_on_s : float, optional
        mirror switched on, s (checked by :func:`check_switch_on`).
    loop_settle_s : float, optional
        the statistics start this long after the switch-on, s.
    mirror : FsmParameters or None, optional
        mirror parameters (default: identified, Eq. 17).
    designs : sequence of PiDesign or None, optional
        PI designs made before (then ``delays_s`` and ``mirror`` are not used).
    switch_on_name : str, optional
        the option or key named when the switch-on time is refused.
    frame_rate_hz : float, optional
        camera frames per second (paper: 10; a fine-guidance sensor: 100 to 1000); its
        period must be a whole number of steps of ``t_s``.
    camera_model : {"sampled", "paper-lowpass"}, optional
        ``"sampled"`` (default: exposure, frames, delay, discrete PI) or ``"paper-lowpass"``
        (the paper's literal first-order low-pass at the frame rate and pure delay).
    exposure_fraction : float, optional
        exposure over frame period, in (0, 1] (sampled camera).

    Returns
    -------
    tuple of FsmCorrection
        one per design.

    Raises
    ------
    SwitchOnError
        A switch-on time that leaves less than ``loop_settle_s + window_s`` of record after it.
    FsmParameterError
        A line of sight of the wrong shape, a delay (frame period, exposure) that is not a whole
        number of steps, a camera parameter out of its range, or no PI meeting the requirements.

    Notes
    -----
    The camera arguments are not used with ``designs`` (each design carries its camera).
    """
    t = np.asarray(t_s, float)
    los = np.asarray(att_rad, float)
    if t.ndim != 1 or t.size < 2 or los.ndim != 2 or los.shape[0] != t.size or los.shape[1] < 2:
        raise FsmParameterError(f"t_s (n,) and att_rad (n, 2 or 3) must agree; got {t.shape} and {los.shape}")
    los = los[:, :2]
    on = check_switch_on(switch_on_s, float(t[0]), float(t[-1]), window_s=window_s, loop_settle_s=loop_settle_s,
                         name=switch_on_name)
    settle = on + loop_settle_s - t[0]
    if designs is None:
        designs = synthesize_pi_per_delay(mirror or identified_parameters(), list(delays_s), frame_rate_hz=frame_rate_hz,
                                          camera_model=camera_model, exposure_fraction=exposure_fraction)
    out = []
    for design in designs:
        res = simulate_fsm_loop(design.loop, t, los, switch_on_s=on, axes=("x", "y"))
        m = pointing_metrics(res.t_s, res.los_rad, window_s=window_s, settle_s=settle, convention=convention,
                             axes=("x", "y"))
        m0 = pointing_metrics(res.t_s, res.los_open_rad, window_s=window_s, settle_s=settle, convention=convention,
                              axes=("x", "y"))
        out.append(FsmCorrection(
            design=design, loop=res, metrics=m, metrics_open=m0,
            requirements={"ape_rad": ape_requirement_rad, "rpe_rad": rpe_requirement_rad},
            assumptions={"switch_on_s": on, "statistics_from_s": on + loop_settle_s,
                         "loop": design.loop.assumptions(), "line_of_sight": "hub attitude x_b, y_b",
                         "delay": "exact delay line at the loop step",
                         "camera": design.loop.ccd.to_dict()},
        ))
    return tuple(out)
