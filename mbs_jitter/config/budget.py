"""The ``[aocs]`` and ``[budget]`` tables of a scenario: attitude control and the jitter budget.

Every field carries its unit and its source (``paper`` or ``assumption``) in the field's
metadata, as :class:`mbs_jitter.config.sadm.SadmConfig` does. The scenario loader
(:func:`mbs_jitter.scenario.load_scenario`) validates them and names the file, key and line
of a bad value.
"""

from __future__ import annotations

from typing import Annotated

import numpy as np
from pydantic import Field, field_validator, model_validator

from mbs_jitter.config._table import ASSUMPTION, PAPER, Table
from mbs_jitter.config._table import field as _f
from mbs_jitter.config.limits import (DEFAULT_CAMERA_MODEL, DEFAULT_CONVENTION, MAX_CASE_DURATION_S, MAX_FSM_DELAY_MS,
                                      MAX_FSM_FRAME_RATE_HZ, MAX_LIST_ENTRIES, MAX_MU, MAX_N_RED, MIN_MU, MIN_N_RED,
                                      MIN_WINDOW_STEPS, CameraModel, Convention)

__all__ = ["AocsConfig", "BudgetConfig", "PAPER", "ASSUMPTION", "REFERENCE_N_RED"]

#: the paper's gearbox reduction (Table 1): its micro-step sweep (Fig. 13) and findings are at it
REFERENCE_N_RED = 180.0



class AocsConfig(Table):
    """Attitude control of the paper's section 3 (Eq. 14): PD per axis on the total static inertia.

    The gains follow from ``w_des`` and ``zeta`` and the diagonal of the spacecraft's inertia
    about its centre of mass (joints at their tilt, flexible modes ignored). Sensors are
    perfect; the wheels are ideal torque sources but for the saturation.
    """

    w_des_rad_s: float = _f(0.06, PAPER, "rad/s", "desired closed-loop pulsation w_des", gt=0.0, le=100.0)
    zeta: float = _f(0.7, PAPER, "-", "desired closed-loop damping ratio zeta_des", gt=0.0, le=10.0)
    torque_limit_N_m: float = _f(0.01, PAPER, "N m", "wheel torque saturation, per axis", gt=0.0, le=100.0)
    control_rate_hz: float = _f(
        100.0, ASSUMPTION, "Hz",
        "rate of the digital PD (sample and zero-order hold); an integer divisor of the structure rate",
        gt=0.0, le=1.0e5,
    )
    attitude_reference_rad: tuple[float, float, float] = _f((0.0, 0.0, 0.0), PAPER, "rad",
                                                            "attitude reference theta_SC,ref (x, y, z)")


class BudgetConfig(Table):
    """The jitter budget: requirements, metrics, the paper's sweep and the simulation steps."""

    ape_requirement_rad: float = _f(180e-6, PAPER, "rad", "APE requirement (each axis of the line of sight)", gt=0.0)
    rpe_requirement_rad: float = _f(25e-9, PAPER, "rad", "RPE requirement over the window", gt=0.0)
    window_s: float = _f(0.1, PAPER, "s", "window Delta t of the RPE requirement", gt=0.0)
    settle_s: float = _f(100.0, PAPER, "s", "settling time discarded before the statistics", ge=0.0)
    duration_s: float = _f(1000.0, PAPER, "s", "simulated duration of each case", gt=0.0, le=MAX_CASE_DURATION_S)
    convention: Convention = _f(
        DEFAULT_CONVENTION, ASSUMPTION, "-",
        "window convention of the MPE/RPE (mbs_jitter.pointing): 'all' (every window placement and every "
        "instant in it, the strict reading of the requirement), 'centred', 'trailing' or 'disjoint'")
    mu: tuple[Annotated[int, Field(ge=MIN_MU, le=MAX_MU)], ...] = _f((1, 2, 4, 8, 16, 32, 64), PAPER, "-",
                                                                      "micro-step ratios of the sweep", min_length=1,
                                                                      max_length=MAX_LIST_ENTRIES)
    n_red: tuple[Annotated[float, Field(ge=MIN_N_RED, le=MAX_N_RED)], ...] = _f(
        (REFERENCE_N_RED,), PAPER, "-", "gearbox reductions of the sweep", min_length=1, max_length=MAX_LIST_ENTRIES)
    structure_dt_s: float = _f(
        2.0e-4, ASSUMPTION, "s",
        "structure step (exact zero-order-hold discretisation) = SADM co-simulation macro step",
        gt=0.0, le=0.1)
    store_dt_s: float = _f(
        1.0e-2, ASSUMPTION, "s",
        "step of the histories written to the results file (the metrics use every structure step)",
        gt=0.0, le=10.0)
    los_axes: tuple[str, ...] = _f(("x", "y"), PAPER, "-", "hub axes that make the line of sight (z reported)")
    fsm_n_red: float = _f(160.0, PAPER, "-", "gearbox reduction of the mirror case (paper section 4.3)", ge=MIN_N_RED)
    fsm_mu: int = _f(64, PAPER, "-", "micro-step ratio of the mirror case", ge=MIN_MU, le=MAX_MU)
    fsm_switch_on_s: float = _f(100.0, PAPER, "s", "time the mirror loop is switched on", ge=0.0)
    fsm_delays_ms: tuple[float, ...] = _f((1.0, 10.0, 20.0), PAPER, "ms", "CCD delays of the mirror designs",
                                          max_length=MAX_LIST_ENTRIES)
    fsm_camera: CameraModel = _f(
        DEFAULT_CAMERA_MODEL, ASSUMPTION, "-",
        "camera model of the mirror loop: sampled (exposure, frames, delay, PI at the frame rate) or "
        "paper-lowpass (the paper's literal first-order low-pass at the frame rate and pure delay)")
    fsm_frame_rate_hz: float = _f(
        10.0, PAPER, "frames/s",
        "camera frame rate (paper: 10; a fine-guidance sensor 100 to 1000); its period a whole number of "
        "structure steps", gt=0.0, le=MAX_FSM_FRAME_RATE_HZ)
    fsm_exposure_fraction: float = _f(1.0, ASSUMPTION, "-", "exposure time over frame period (sampled camera)",
                                      gt=0.0, le=1.0)

    @field_validator("mu", "n_red", "fsm_delays_ms")
    @classmethod
    def _once(cls, v: tuple) -> tuple:
        # a repeated entry would run (or design) the same case twice
        for j, x in enumerate(v):
            if x in v[:j]:
                raise ValueError(f"repeats {x:g}: give each entry once")
        return v

    @model_validator(mode="after")
    def _consistent(self):
        steps = self.window_s / self.structure_dt_s
        if steps < MIN_WINDOW_STEPS * (1.0 - 1e-9):
            raise ValueError(f"window_s = {self.window_s:g} s is {steps:.3g} structure step(s) of structure_dt_s = "
                             f"{self.structure_dt_s:g} s: the RPE window needs at least {MIN_WINDOW_STEPS} steps "
                             f"(window_s >= {MIN_WINDOW_STEPS * self.structure_dt_s:g} s)")
        if self.settle_s + self.window_s >= self.duration_s:
            raise ValueError(f"settle_s + window_s = {self.settle_s + self.window_s} s must be below "
                             f"duration_s = {self.duration_s} s")
        ratio = self.store_dt_s / self.structure_dt_s
        if ratio < 1.0 - 1e-9 or abs(ratio - round(ratio)) > 1e-6:
            raise ValueError(f"store_dt_s = {self.store_dt_s} s must be an integer multiple of "
                             f"structure_dt_s = {self.structure_dt_s} s")
        bad = [a for a in self.los_axes if a not in ("x", "y", "z")]
        if bad or not self.los_axes:
            raise ValueError(f"los_axes must be hub axes among 'x', 'y', 'z', got {list(self.los_axes)}")
        if any(not np.isfinite(d) or not 0.0 <= d <= MAX_FSM_DELAY_MS for d in self.fsm_delays_ms):
            raise ValueError(f"fsm_delays_ms must each be in [0, {MAX_FSM_DELAY_MS:g}] ms, got "
                             f"{list(self.fsm_delays_ms)}")
        if self.fsm_camera == "sampled":
            for key, value in (("fsm_frame_rate_hz", 1.0 / self.fsm_frame_rate_hz),
                               ("fsm_exposure_fraction", self.fsm_exposure_fraction / self.fsm_frame_rate_hz)):
                r = value / self.structure_dt_s
                if r < 1.0 - 1e-9 or abs(r - round(r)) > 1e-6 * max(1.0, r):
                    what = "frame period" if key == "fsm_frame_rate_hz" else "exposure"
                    raise ValueError(f"{key}: the {what} {value:g} s must be a whole multiple of structure_dt_s = "
                                     f"{self.structure_dt_s} s (the camera is simulated at the structure step)")
        return self



def control_every(aocs: AocsConfig, structure_dt_s: float) -> int:
    """Structure steps per control update (the controller period over the structure step).

    Parameters
    ----------
    aocs : AocsConfig
        the ``[aocs]`` table (its control rate).
    structure_dt_s : float
        the structure's time step, s.

    Returns
    -------
    int
        the number of structure steps per control update.

    Raises
    ------
    ValueError
        If the control period is not an integer multiple of the structure step.
    """
    r = 1.0 / (aocs.control_rate_hz * structure_dt_s)
    if r < 1.0 - 1e-9 or abs(r - round(r)) > 1e-6:
        raise ValueError(f"[aocs] control_rate_hz = {aocs.control_rate_hz} Hz: its period must be an integer "
                         f"multiple of the structure step {structure_dt_s} s")
    return int(round(r))
