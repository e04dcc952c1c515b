"""Worst-case verification of the LFT analysis in the time domain.

The worst-case gain of the SADM torque -> line-of-sight (y) channel of the PD attitude loop,
searched over the scenario's ``[uncertainty]`` box (every tilt and the uncertain parameters,
:func:`mbs_jitter.lft.robustness.worst_case_gain`), gives a parameter set; the spacecraft at
that set (:meth:`mbs_jitter.lft.spacecraft_lft.SpacecraftLFT.build`, the direct builder) is then
run through the time-domain budget (:func:`mbs_jitter.budget.closed_loop.simulate_case`) and
compared with the nominal spacecraft under the same SADM case.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from mbs_jitter.campaign.summary import ResultPart
from mbs_jitter.results import PerAxis

__all__ = ["verify_lft_worst_case", "LftWorstCase", "WorstCaseGainResult", "TimeDomainMaxima", "LftCase",
           "TimeDomainPair"]

NOTE = ("worst case of the LFT: largest peak gain of the drive torque -> att_y channel of the PD loop "
        "over 0.1-100 Hz, searched on the [uncertainty] box; both spacecraft run the same SADM case")


@dataclass(frozen=True)
class WorstCaseGainResult(ResultPart):
    """The LFT's worst case: its peak gain and the nominal one [rad/(N m)], frequency [Hz], parameters.

    Attributes
    ----------
    gain_rad_per_N_m : float
        peak gain of the worst case [rad/(N m)].
    nominal_gain_rad_per_N_m : float
        peak gain of the nominal spacecraft [rad/(N m)].
    frequency_hz : float
        frequency of the worst case's peak [Hz].
    parameters : Mapping[str, float]
        the LFT parameters' values of the worst case.
    channel : tuple[tuple[str, ...], tuple[str, ...]]
        the channel's input and output names.
    """

    gain_rad_per_N_m: float
    nominal_gain_rad_per_N_m: float
    frequency_hz: float
    parameters: Mapping[str, float]
    channel: tuple[tuple[str, ...], tuple[str, ...]]


@dataclass(frozen=True)
class TimeDomainMaxima(ResultPart):
    """Maxima of one spacecraft's time-domain budget (rad per axis) and whether the RPE is met.

    Attributes
    ----------
    ape_max_rad : PerAxis
        APE maximum per axis [rad].
    rpe_max_rad : PerAxis
        RPE maximum per axis [rad].
    rpe_ok : bool
        the largest RPE is within the ``[budget]`` table's RPE requirement.
    """

    ape_max_rad: PerAxis
    rpe_max_rad: PerAxis
    rpe_ok: bool


@dataclass(frozen=True)
class TimeDomainPair(ResultPart):
    """The nominal spacecraft's and the LFT worst case's time-domain budgets.

    Attributes
    ----------
    nominal : TimeDomainMaxima
        the nominal spacecraft's.
    lft_worst_case : TimeDomainMaxima
        the LFT worst case's.
    """

    nominal: TimeDomainMaxima
    lft_worst_case: TimeDomainMaxima


@dataclass(frozen=True)
class LftCase(ResultPart):
    """The SADM case both spacecraft run: micro-step ratio, gear ratio, duration and settling [s].

    Attributes
    ----------
    mu : int
        micro-step ratio.
    n_red : float
        gear ratio.
    duration_s : float
        duration of the time-domain budget [s].
    settle_s : float
        settling time before its statistics [s].
    """

    mu: int
    n_red: float
    duration_s: float
    settle_s: float


@dataclass(frozen=True)
class LftWorstCase(ResultPart):
    """What :func:`verify_lft_worst_case` found (``wall_s``: its wall time [s]).

    Attributes
    ----------
    worst_case_gain : WorstCaseGainResult
        the LFT's worst case.
    case : LftCase
        the SADM case both spacecraft run.
    time_domain : TimeDomainPair
        both spacecraft's time-domain budgets.
    wall_s : float
        wall time of the verification [s].
    notes : tuple[str, ...]
        what the figures rest on.
    """

    worst_case_gain: WorstCaseGainResult
    case: LftCase
    time_domain: TimeDomainPair
    wall_s: float
    notes: tuple[str, ...] = (NOTE,)


def verify_lft_worst_case(scenario, *, mu: int | None = None, n_red: float | None = None,
                          duration_s: float = 130.0, settle_s: float = 100.0) -> LftWorstCase:
    """Time-domain APE/RPE maxima of the LFT's worst case and of the nominal spacecraft.

    Parameters
    ----------
    scenario : Scenario
        the validated :class:`~mbs_jitter.scenario.Scenario` (with an ``[uncertainty]`` table).
    mu : int or None, optional
        the SADM case's micro-step ratio (default: the scenario's ``[sadm]``).
    n_red : float or None, optional
        the SADM case's gear ratio (default: the scenario's ``[sadm]``).
    duration_s, settle_s : float, optional
        the time-domain budget's duration and settling [s].

    Returns
    -------
    LftWorstCase
        the worst case, the SADM case and both time-domain budgets.

    Raises
    ------
    ScenarioError
        No ``[uncertainty]`` table, or no revolute joint (no SADM torque channel).
    """
    from mbs_jitter import signals as sg
    from mbs_jitter.aocs import PDAttitudeControl
    from mbs_jitter.budget.closed_loop import simulate_case
    from mbs_jitter.errors import ScenarioError
    from mbs_jitter.lft.analysis import worst_pointing_case
    from mbs_jitter.lft.spacecraft_lft import spacecraft_lft
    from mbs_jitter.lft.study import closed_loop
    from mbs_jitter.scenario import build_spacecraft

    t0 = time.perf_counter()
    scen = scenario
    if scen.uncertainty is None:
        raise ScenarioError(f"{scen.source}: the scenario has no [uncertainty] table (the LFT's parameters)")
    sadm, aocs, budget = scen.tables()
    mu = sadm.mu if mu is None else int(mu)
    n_red = sadm.n_red if n_red is None else float(n_red)
    sc = build_spacecraft(scen)
    if not sc.joints:
        raise ScenarioError(f"{scen.source}: no revolute joint, so no SADM torque channel to verify")
    L = spacecraft_lft(sc, scen.uncertainty, positions="attitude")
    CL = closed_loop(L, PDAttitudeControl.from_config(aocs))
    # the worst tilt and parameters of the RPE-weighted drive torque -> att_y gain (lft.analysis)
    wc = worst_pointing_case(CL, sg.joint_torque(sc.joints[0].name), budget.window_s)
    b = budget.with_updates(duration_s=float(duration_s), settle_s=float(settle_s))
    runs = []
    for craft in (sc, L.build(wc.values)):
        case = simulate_case(craft, sadm, aocs, b, mu=mu, n_red=n_red)
        rpe = PerAxis.of(case.rpe_max_rad)
        runs.append(TimeDomainMaxima(PerAxis.of(case.ape_max_rad), rpe, rpe.max() <= budget.rpe_requirement_rad))
    gain = WorstCaseGainResult(float(wc.gain), float(wc.nominal_gain), float(wc.frequency_hz),
                               {k: float(v) for k, v in wc.values.items()}, (tuple(wc.inputs), tuple(wc.outputs)))
    return LftWorstCase(gain, LftCase(mu, n_red, float(duration_s), float(settle_s)), TimeDomainPair(*runs),
                        time.perf_counter() - t0)
