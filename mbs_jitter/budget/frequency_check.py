"""The budget report's frequency-domain part: the closed loop built once, its torque response, the
SADM harmonics drawn on it, and the frequency check of a stationary case.

The job (:func:`mbs_jitter.jobs.budget.run_budget`) builds the spacecraft's linear closed loop
once in its own process (:func:`loop_model`: the scenario's spacecraft with ``J_Gear``, the
structure discretised at the budget's step, the PD gains of ``[aocs]``); the report's torque ->
line-of-sight response (:func:`torque_response`) and the frequency check (:func:`frequency_check`:
the frequency-domain RMS RPE of the stationary case, :data:`FREQUENCY_CHECK_MU` at the sweep's
main reduction, against its time domain) both use that one model. The workers of the sweep build
their own (:func:`mbs_jitter.budget.study.run_case`); nothing here changes what they compute.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from mbs_jitter.budget.closed_loop import CaseSummary, DiscreteStructure
    from mbs_jitter.config.budget import AocsConfig, BudgetConfig
    from mbs_jitter.config.sadm import SadmConfig
    from mbs_jitter.scenario import Scenario

__all__ = ["LoopModel", "FrequencyCheck", "loop_model", "torque_response", "harmonic_lines", "frequency_check",
           "HISTORY_MU", "FREQUENCY_CHECK_MU", "FREQUENCY_CHECK_RECORD_S", "FREQUENCY_CHECK_MAX_SETTLE_S",
           "RESPONSE_F_MIN_HZ", "RESPONSE_F_MAX_HZ", "RESPONSE_POINTS"]

#: micro-step ratio of the case whose histories are plotted (the paper's first mode meeting the RPE)
HISTORY_MU = 4
#: micro-step ratio of the frequency-domain check (a stationary case: the array slides, the condition
#: of the linear drive train of :mod:`mbs_jitter.budget.frequency`)
FREQUENCY_CHECK_MU = 16
#: recorded time of the frequency-domain check's SADM run after its settling, s (the Welch segments of
#: :func:`mbs_jitter.budget.frequency.frequency_budget` are 16 s: a few of them averaged)
FREQUENCY_CHECK_RECORD_S = 60.0
#: longest settling of the check's SADM run, s: the ``[budget]`` settling, at most this (an assumption:
#: the rigid-load run has no attitude loop to settle, and the cap keeps the check's run short)
FREQUENCY_CHECK_MAX_SETTLE_S = 60.0
#: lowest frequency of the report's torque -> line-of-sight response, Hz (the figure's left edge, a
#: decade below 1 Hz)
RESPONSE_F_MIN_HZ = 0.1
#: highest frequency of the torque response and of its harmonics, Hz: the band the frequency check
#: keeps (the ``f_max_hz`` default of :func:`mbs_jitter.budget.frequency.frequency_budget`)
RESPONSE_F_MAX_HZ = 200.0
#: points of the torque response, log-spaced (about 460 per decade, so the lightly damped modes' peaks are drawn)
RESPONSE_POINTS = 1500


@dataclass(frozen=True)
class LoopModel:
    """The spacecraft's closed loop as the report needs it, built once per process (:func:`loop_model`).

    Attributes
    ----------
    structure : DiscreteStructure
        The structure with ``J_Gear``, discretised at the budget's structure step
        (:class:`mbs_jitter.budget.closed_loop.DiscreteStructure`).
    kp : ndarray
        (3,) proportional gains of the ``[aocs]`` PD design for the spacecraft's inertia.
    kv : ndarray
        (3,) rate gains of the same design.
    """

    structure: DiscreteStructure
    kp: np.ndarray
    kv: np.ndarray


def loop_model(scenario: Scenario, sadm: SadmConfig, aocs: AocsConfig, budget: BudgetConfig) -> LoopModel:
    """Build the scenario's spacecraft, add ``J_Gear``, discretise it and compute the PD gains, once.

    Parameters
    ----------
    scenario : Scenario
        The validated scenario (its spacecraft).
    sadm : SadmConfig
        The sweep's ``[sadm]`` table (``J_Gear``).
    aocs : AocsConfig
        The ``[aocs]`` table (the PD design).
    budget : BudgetConfig
        The sweep's ``[budget]`` table (the structure step).

    Returns
    -------
    LoopModel
        The discretised structure and the PD gains.
    """
    from mbs_jitter.aocs import PDAttitudeControl
    from mbs_jitter.budget.closed_loop import discretise_structure, with_gear_inertia
    from mbs_jitter.scenario import build_spacecraft

    sc = build_spacecraft(scenario)
    st = discretise_structure(with_gear_inertia(sc, sadm.j_gear_kg_m2), budget.structure_dt_s)
    kp, kv = PDAttitudeControl.from_config(aocs).gains(np.diag(sc.mass_properties().inertia_com_kg_m2))
    return LoopModel(st, kp, kv)


def torque_response(model: LoopModel) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """The synchronised SADM torque -> line of sight response drawn in the report, x and y axes.

    :data:`RESPONSE_POINTS` log-spaced frequencies from :data:`RESPONSE_F_MIN_HZ` to
    :data:`RESPONSE_F_MAX_HZ` (:func:`mbs_jitter.budget.frequency.torque_to_los_response`).

    Parameters
    ----------
    model : LoopModel
        The closed loop (:func:`loop_model`).

    Returns
    -------
    tuple of ndarray and dict
        ``(freq_hz, {"x": |LOS_x / C|, "y": |LOS_y / C|})``, Hz and rad/(N m).
    """
    from mbs_jitter.budget.frequency import torque_to_los_response

    freq_hz = np.logspace(math.log10(RESPONSE_F_MIN_HZ), math.log10(RESPONSE_F_MAX_HZ), RESPONSE_POINTS)
    mag = torque_to_los_response(model.structure, model.kp, model.kv, freq_hz)
    return freq_hz, {a: mag[a] for a in "xy"}


def harmonic_lines(mus: Sequence[int], n_red: float, sadm: SadmConfig, budget: BudgetConfig,
                   f_max_hz: float = RESPONSE_F_MAX_HZ) -> dict[str, np.ndarray]:
    """The SADM harmonics drawn on the torque response: the sweep's coarsest, middle (nearest
    :data:`HISTORY_MU`) and finest micro-step ratios at its main reduction, and the mirror case of
    the ``[budget]`` table; each case once, its first 8, 6, 4 and 4 harmonics.

    Parameters
    ----------
    mus : sequence of int
        The sweep's micro-step ratios.
    n_red : float
        The sweep's main reduction (:func:`mbs_jitter.jobs.budget.main_reduction`).
    sadm : SadmConfig
        The ``[sadm]`` table (the array's speed, the motor's full step).
    budget : BudgetConfig
        The ``[budget]`` table (the mirror case, ``fsm_mu`` and ``fsm_n_red``).
    f_max_hz : float
        Highest harmonic, Hz.

    Returns
    -------
    dict of str to ndarray
        Label (``"mu=<mu>, N_red=<N>, harmonics 1-<k>"``) -> line frequencies, Hz.
    """
    from mbs_jitter.budget.frequency import harmonics_hz

    ordered = sorted(mus)
    middle = min(ordered, key=lambda m: abs(m - HISTORY_MU))
    lines = [(ordered[0], n_red, 8), (middle, n_red, 6), (ordered[-1], n_red, 4), (budget.fsm_mu, budget.fsm_n_red, 4)]
    seen: set = set()
    out = {}
    for m, n, k in lines:
        if (m, n) in seen:
            continue
        seen.add((m, n))
        out[f"mu={m}, N_red={n:g}, harmonics 1-{k}"] = harmonics_hz(m, n, sadm.omega_sa_deg_s, sadm.alpha_full_deg,
                                                                    f_max_hz)[:k]
    return out


@dataclass(frozen=True)
class FrequencyCheck:
    """The frequency-domain RMS RPE of a stationary case against its time domain (y axis).

    Attributes
    ----------
    case : str
        The case, in words.
    rms_rpe_y_time_domain_rad : float
        RMS RPE on y of the sweep's case (time domain), rad.
    rms_rpe_y_frequency_domain_rad : float
        RMS RPE on y of the frequency-domain budget, rad.
    ratio_frequency_to_time : float or None
        Their ratio (None when the time domain's is 0).
    frequency_domain_wall_s : float
        Wall time of the frequency-domain budget, s.
    frequency_domain_record_s : float
        Recorded time of its SADM run, s.
    assumptions : mapping
        What the frequency-domain budget rests on (read-only).
    """

    case: str
    rms_rpe_y_time_domain_rad: float
    rms_rpe_y_frequency_domain_rad: float
    ratio_frequency_to_time: float | None
    frequency_domain_wall_s: float
    frequency_domain_record_s: float
    assumptions: Mapping[str, Any]

    def __post_init__(self) -> None:
        object.__setattr__(self, "assumptions", MappingProxyType(dict(self.assumptions)))

    def to_dict(self) -> dict[str, Any]:
        """The check as JSON data (keys as the fields).

        Returns
        -------
        dict
            The fields, ``assumptions`` as a plain dict.
        """
        return {"case": self.case, "rms_rpe_y_time_domain_rad": self.rms_rpe_y_time_domain_rad,
                "rms_rpe_y_frequency_domain_rad": self.rms_rpe_y_frequency_domain_rad,
                "ratio_frequency_to_time": self.ratio_frequency_to_time,
                "frequency_domain_wall_s": self.frequency_domain_wall_s,
                "frequency_domain_record_s": self.frequency_domain_record_s,
                "assumptions": {str(k): v for k, v in self.assumptions.items()}}


def frequency_check(cases: Sequence[CaseSummary], n_red: float, model: LoopModel, sadm: SadmConfig,
                    budget: BudgetConfig) -> FrequencyCheck | None:
    """Frequency-domain RMS RPE of the stationary case (:data:`FREQUENCY_CHECK_MU` at ``n_red``) against
    its time domain.

    A rigid-load SADM run (one wing; the ``[budget]`` settling, at most
    :data:`FREQUENCY_CHECK_MAX_SETTLE_S`, then :data:`FREQUENCY_CHECK_RECORD_S` recorded) drives the
    linear closed loop (:func:`mbs_jitter.budget.frequency.frequency_budget`). An RMS compares like
    with like: the ``"all"`` maximum has no frequency weighting, and its RMS is the statistical one
    (t uniform in the window, ``1 - sinc^2(x/2)``), that of disjoint windows in the time domain; any
    other convention is compared with itself.

    Parameters
    ----------
    cases : sequence of CaseSummary
        The sweep's finished cases.
    n_red : float
        The sweep's main reduction.
    model : LoopModel
        The closed loop (:func:`loop_model`).
    sadm : SadmConfig
        The sweep's ``[sadm]`` table.
    budget : BudgetConfig
        The sweep's ``[budget]`` table (settling, window, convention).

    Returns
    -------
    FrequencyCheck or None
        None when the stationary case is not among ``cases``.
    """
    from mbs_jitter.budget.frequency import frequency_budget
    from mbs_jitter.sadm.simulate import simulate_rigid

    mu = FREQUENCY_CHECK_MU
    case = next((c for c in cases if c.mu == mu and abs(c.n_red - n_red) < 1e-9), None)
    if case is None:
        return None
    t0 = time.perf_counter()
    settle = min(FREQUENCY_CHECK_MAX_SETTLE_S, budget.settle_s)
    cfg = sadm.with_updates(mu=mu, n_red=n_red, duration_s=settle + FREQUENCY_CHECK_RECORD_S, n_wings=1)
    run = simulate_rigid(cfg)
    keep = run.time_s >= settle
    conv = "disjoint" if budget.convention == "all" else budget.convention
    fb = frequency_budget(model.structure, model.kp, model.kv, cfg, run.time_s[keep],
                          run.signal("rotor_angle_rad")[keep], window_s=budget.window_s, convention=conv)
    f = float(fb.metrics.rpe.rms_exact()["y"])
    by_conv = case.rpe_rms_rad_by_convention
    t = by_conv[conv].y if by_conv is not None else case.rpe_rms_rad.y
    return FrequencyCheck(
        case=f"mu = {mu}, N_red = {n_red:g} (stationary: the array slides); RMS RPE on {conv} windows "
             f"(time domain) against the {conv} weight (frequency domain)",
        rms_rpe_y_time_domain_rad=t, rms_rpe_y_frequency_domain_rad=f,
        ratio_frequency_to_time=f / t if t > 0 else None, frequency_domain_wall_s=time.perf_counter() - t0,
        frequency_domain_record_s=FREQUENCY_CHECK_RECORD_S, assumptions=fb.assumptions)
