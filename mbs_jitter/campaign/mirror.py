"""The mirror stage of a campaign sample: the fast steering mirror on the sample's line of sight.

When the campaign table asks for it (``mirror = true``, or an ``fsm_delay_ms`` /
``fsm_frame_rate_hz`` parameter), each time-domain sample's line of sight (the hub attitude
about x_b and y_b at every structure step) goes through the mirror loop of
:func:`mbs_jitter.fsm.correction.correct_line_of_sight`, the project's one way to apply it: a
PI designed for the sample's CCD delay and camera frame rate
(:func:`mbs_jitter.fsm.design.synthesize_pi`), the loop simulated with its exact delay line,
switched on at ``fsm_switch_on_s`` (unset: the sample's settling time), its APE and RPE from
:data:`~mbs_jitter.fsm.correction.LOOP_SETTLE_S` after the switch-on.

The camera is one of :mod:`mbs_jitter.fsm`'s models (``fsm_camera``: the realisable sampled
camera, exposure over the frame, sampling at the frame rate, the processing delay, the PI
discrete at the frame rate; or ``"paper-lowpass"``, the paper's literal continuous low-pass at
the frame rate), at ``fsm_frame_rate_hz`` with ``fsm_exposure_fraction`` of the frame: the
campaign table's values, else the scenario's ``[budget]`` camera (the budget's mirror case and
the ``fsm`` command use the same). The loop's delay line runs at the structure
step, so a delay is rounded to a whole number of steps (the delay used is recorded beside the
one asked). Designs are kept per process for each camera: a discrete parameter designs once
per worker.
"""

from __future__ import annotations

import functools
from typing import Any

from mbs_jitter.config.campaign import CampaignConfig

__all__ = ["mirror_settings", "camera", "check_mirror", "mirror_stage", "mirror_assumptions", "LOS_AXES"]

#: the axes the mirror corrects (the line of sight: hub x_b and y_b)
LOS_AXES = ("x", "y")


def camera(cfg: CampaignConfig, budget) -> dict[str, Any]:
    """``{"camera", "frame_rate_hz", "exposure_fraction"}`` not varied: the campaign table's values,
    else the ``[budget]`` table's ``fsm_camera``, ``fsm_frame_rate_hz``, ``fsm_exposure_fraction``.

    Parameters
    ----------
    cfg : CampaignConfig
        the campaign table.
    budget : BudgetConfig
        the ``[budget]`` table.

    Returns
    -------
    dict[str, Any]
        the camera model (str), the frame rate [Hz] and the exposure fraction (float).
    """
    def pick(own, theirs):
        return theirs if own is None else own

    return {"camera": str(pick(cfg.fsm_camera, budget.fsm_camera)),
            "frame_rate_hz": float(pick(cfg.fsm_frame_rate_hz, budget.fsm_frame_rate_hz)),
            "exposure_fraction": float(pick(cfg.fsm_exposure_fraction, budget.fsm_exposure_fraction))}


def mirror_settings(cfg: CampaignConfig, budget, values: dict[str, float]) -> dict[str, Any]:
    """``{"delay_ms", "frame_rate_hz", "camera", "exposure_fraction"}`` of a sample: its parameters,
    else the fixed values (:func:`camera`; the delay: the table's ``fsm_delay_ms``).

    Parameters
    ----------
    cfg : CampaignConfig
        the campaign table.
    budget : BudgetConfig
        the ``[budget]`` table.
    values : dict[str, float]
        the sample's parameter values.

    Returns
    -------
    dict[str, Any]
        the four settings of the sample.
    """
    out = camera(cfg, budget)
    out["delay_ms"] = float(values.get("fsm_delay_ms", cfg.fsm_delay_ms))
    if "fsm_frame_rate_hz" in values:
        out["frame_rate_hz"] = float(values["fsm_frame_rate_hz"])
    return out


def _switch_on_s(cfg: CampaignConfig, settle_s: float) -> float:
    return float(settle_s if cfg.fsm_switch_on_s is None else cfg.fsm_switch_on_s)


def check_mirror(cfg: CampaignConfig, budget) -> None:
    """Refuse a mirror stage whose switch-on leaves too little record, before any sample.

    Parameters
    ----------
    cfg : CampaignConfig
        the campaign table; nothing is checked when its mirror stage is off.
    budget : BudgetConfig
        the ``[budget]`` table (RPE window, time window).

    Raises
    ------
    mbs_jitter.fsm.correction.SwitchOnError
        Naming ``campaign.fsm_switch_on_s``, its value and the allowed range.
    """
    if not cfg.mirror_on:
        return
    from mbs_jitter.fsm.correction import check_switch_on

    duration_s, settle_s = cfg.time_window(budget)
    check_switch_on(_switch_on_s(cfg, settle_s), 0.0, duration_s, window_s=float(budget.window_s),
                    name="campaign.fsm_switch_on_s" + ("" if cfg.fsm_switch_on_s is not None
                                                       else " (unset: the sample's settling time)"))


@functools.lru_cache(maxsize=64)
def _design(delay_s: float, frame_rate_hz: float, camera: str, exposure_fraction: float):
    from mbs_jitter.fsm.design import synthesize_pi_per_delay
    from mbs_jitter.fsm.model import identified_parameters

    return synthesize_pi_per_delay(identified_parameters(), [delay_s], frame_rate_hz=frame_rate_hz,
                                   camera_model=camera, exposure_fraction=exposure_fraction)[0]


def mirror_stage(cfg: CampaignConfig, budget, values: dict[str, float], t_s, att_rad, *, settle_s: float,
                 convention: str) -> dict[str, Any]:
    """The mirror on one sample's line of sight: the record's ``fsm`` part.

    Parameters
    ----------
    cfg : CampaignConfig
        the campaign table (the mirror stage on).
    budget : BudgetConfig
        the ``[budget]`` table (requirements, RPE window).
    values : dict[str, float]
        the sample's parameter values.
    t_s, att_rad : array_like, shape (n,) and (n, 3)
        the sample's structure-step times [s] and hub attitude [rad] (x, y, z).
    settle_s : float
        the sample's settling time [s] (the switch-on when the table gives none).
    convention : str
        the RPE window convention of the sample.

    Returns
    -------
    dict
        ``delay_ms`` (used, a whole number of structure steps), ``delay_asked_ms``,
        ``frame_rate_hz``, ``camera``, ``exposure_fraction``, ``switch_on_s``, ``statistics_from_s``, ``design`` (the PI design:
        gains, margins, crossover), ``ape_max_rad`` and ``rpe_max_rad`` of the corrected line of
        sight and ``rpe_open_max_rad`` of the uncorrected one over the same samples (per axis x,
        y, rad).

    Raises
    ------
    mbs_jitter.fsm.model.FsmParameterError
        No PI design meets the margins at this delay and frame rate (the sample is recorded as failed).
    """
    import numpy as np

    from mbs_jitter.fsm.correction import LOOP_SETTLE_S, correct_line_of_sight

    s = mirror_settings(cfg, budget, values)
    t = np.asarray(t_s, float)
    dt = float(t[1] - t[0])
    steps = int(round(1e-3 * s["delay_ms"] / dt))
    delay_s = steps * dt
    design = _design(delay_s, s["frame_rate_hz"], s["camera"], s["exposure_fraction"])
    on = _switch_on_s(cfg, settle_s)
    corr = correct_line_of_sight(t, att_rad, designs=[design], ape_requirement_rad=budget.ape_requirement_rad,
                                 rpe_requirement_rad=budget.rpe_requirement_rad, window_s=budget.window_s,
                                 convention=convention, switch_on_s=on, switch_on_name="campaign.fsm_switch_on_s")[0]
    return {"delay_ms": 1e3 * delay_s, "delay_asked_ms": s["delay_ms"], "frame_rate_hz": s["frame_rate_hz"],
            "camera": s["camera"], "exposure_fraction": s["exposure_fraction"], "switch_on_s": on, "statistics_from_s": on + LOOP_SETTLE_S, "design": design.to_dict(),
            "ape_max_rad": {a: float(corr.ape_max_rad[a]) for a in LOS_AXES},
            "rpe_max_rad": {a: float(corr.rpe_max_rad[a]) for a in LOS_AXES},
            "rpe_open_max_rad": {a: float(corr.rpe_open_max_rad[a]) for a in LOS_AXES}}


def mirror_assumptions(cfg: CampaignConfig, budget) -> dict[str, str]:
    """What the mirror figures rest on (for the campaign's ``assumptions``); empty without the mirror.

    Parameters
    ----------
    cfg : CampaignConfig
        the campaign table.
    budget : BudgetConfig
        the ``[budget]`` table (the camera's values when the table gives none).

    Returns
    -------
    dict[str, str]
        one sentence per assumption, by key.
    """
    if not cfg.mirror_on:
        return {}
    from mbs_jitter.fsm.correction import LOOP_SETTLE_S

    delay = "varied (parameter fsm_delay_ms)" if "fsm_delay_ms" in cfg.parameters else f"{cfg.fsm_delay_ms:g} ms"
    cam = camera(cfg, budget)
    if "fsm_frame_rate_hz" in cfg.parameters:
        rate = "varied (parameter fsm_frame_rate_hz)"
    else:
        rate = f"{cam['frame_rate_hz']:g} frames/s" + ("" if cfg.fsm_frame_rate_hz is not None else
                                                       " of the [budget] table")
    on = ("the sample's settling time" if cfg.fsm_switch_on_s is None else f"{cfg.fsm_switch_on_s:g} s")
    return {
        "mirror": (f"fast steering mirror on the line of sight (x_b, y_b) of each time-domain sample: identified "
                   f"mirror (Eq. 17), PI designed per sample for its CCD delay ({delay}) and frame rate ({rate}) "
                   f"at 45 deg / 6 dB / 0.7, switched on at {on}, statistics from {LOOP_SETTLE_S:g} s later"),
        "mirror_camera": (f"{cam['camera']} camera (mbs_jitter.fsm.loop), exposure {cam['exposure_fraction']:g} of "
                          "the frame" + ("" if cfg.fsm_camera is not None and cfg.fsm_exposure_fraction is not None
                                         else " (unset in the campaign table: the [budget] table's camera)")
                          + "; the delay rounded to a whole number of structure steps"),
        "mirror_requirement_met": "both line-of-sight axes (x, y) at or below the requirement",
    }
