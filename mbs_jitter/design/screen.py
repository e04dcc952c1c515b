"""One evaluation of the search: a design's robust frequency-domain screen, its power and torque margin.

A design is a point of the ``[design]`` space (:mod:`mbs_jitter.config.design`): values of
``[sadm]`` fields and, optionally, the mirror. :func:`design_sadm` applies it to the scenario's
drive (validated again: a point the drive model refuses fails its evaluation, recorded).

The pointing screen is the calibration's (:mod:`mbs_jitter.budget.screen`): the drive's command
lines (the micro-step staircase's harmonics ``step / (pi k)`` at ``k f_mu`` and the detent line
``K_D / (p K_t I_peak N_red)`` at the full-step frequency) through the linear model with the
gearbox springs closed (``drive_model``), each weighted by the exact worst case of a sinusoid on
the "all" RPE convention (``rpe_all_weight``) and summed (the triangle inequality). The APE screen
is the sum of the lines' amplitudes on the hub (the periodic part's peak; the mean pointing offset
is not in it). With the mirror, each line is multiplied by what the mirror's loop leaves of it
(:func:`mbs_jitter.fsm.design.line_rejection`, the PI of the campaign's mirror stage: 45 deg,
6 dB, 0.7 damping). It ranks; it is not a bound of the simulation (the current loop, friction and
the rotor's own dynamics are not in it: budget README, mu = 4: 12.8 nrad screened, 16.3 simulated),
which is why the candidates are verified in the time domain (:mod:`mbs_jitter.design.verify`).

Robustness: the figure of a design is the worst, over the nominal case and the samples of the
scenario's ``[uncertainty]`` box (the campaign's parameters, :func:`mbs_jitter.campaign.tables.uncertainty_parameters`,
drawn by the campaign's Latin hypercube plan with the design's seed), of the worst axis. The
spacecraft of each sample is built once per process (:func:`_spacecraft`). An evaluation runs
on one BLAS thread wherever it runs (``threadpoolctl``): a worker process's, a worker thread's or
the command's own, so its figures do not depend on where it ran, and the small solves do not
contend for the cores (on this loaded 2-core machine, 3 evaluations took 32 s on the default
OpenBLAS threads and 1.2 s on one).
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from mbs_jitter.config.design import MIRROR_VARIABLES, SADM_VARIABLES, DesignConfig

__all__ = ["design_sadm", "uncertainty_samples", "evaluate_design", "DesignTask", "mirror_of", "MIRROR_DEFAULTS"]

#: the mirror's values when the space does not vary them: the paper's 10 ms CCD delay and the [budget] camera
MIRROR_DEFAULTS = {"fsm_delay_ms": 10.0}


def design_sadm(sadm, params: Mapping[str, float]):
    """The drive ``sadm`` with the design's ``[sadm]`` variables applied (``mu`` a whole number).

    Parameters
    ----------
    sadm : SadmConfig
        the scenario's drive.
    params : Mapping[str, float]
        the design's values by variable name.

    Returns
    -------
    SadmConfig
        the validated drive.

    Raises
    ------
    mbs_jitter.config.sadm.SadmConfigError
        A combination the drive model refuses.
    """
    up: dict[str, Any] = {}
    for name, v in params.items():
        if name in SADM_VARIABLES:
            up[name] = int(round(v)) if name == "mu" else float(v)
    return sadm.with_updates(**up) if up else sadm


def mirror_of(params: Mapping[str, float], budget) -> dict[str, Any] | None:
    """The design's mirror (delay, frame rate, camera, exposure), or None without one.

    Parameters
    ----------
    params : Mapping[str, float]
        the design's values.
    budget : BudgetConfig
        the scenario's ``[budget]`` table (the camera the space does not vary).

    Returns
    -------
    dict or None
        ``delay_ms``, ``frame_rate_hz``, ``camera``, ``exposure_fraction``; None when ``mirror`` is 0 or absent.
    """
    if not params.get("mirror", 0.0):
        return None
    return {"delay_ms": float(params.get("fsm_delay_ms", MIRROR_DEFAULTS["fsm_delay_ms"])),
            "frame_rate_hz": float(params.get("fsm_frame_rate_hz", budget.fsm_frame_rate_hz)),
            "camera": str(budget.fsm_camera), "exposure_fraction": float(budget.fsm_exposure_fraction)}


def uncertainty_samples(scenario, n: int, seed: int) -> tuple[dict[str, float], ...]:
    """The nominal case (``{}``) and ``n`` samples of the scenario's ``[uncertainty]`` box.

    The campaign's own parameters and plan (:func:`mbs_jitter.campaign.tables.uncertainty_parameters`,
    Latin hypercube of :mod:`mbs_jitter.campaign.plan` with ``seed``): the samples a campaign with
    ``from_uncertainty = true`` would draw.

    Parameters
    ----------
    scenario : Scenario
        the validated scenario.
    n : int
        samples beside the nominal case (0: the nominal case alone; also without ``[uncertainty]``).
    seed : int
        the plan's seed.

    Returns
    -------
    tuple of dict
        the nominal ``{}`` then each sample's parameter values.
    """
    if n == 0 or scenario.uncertainty is None:
        return ({},)
    from mbs_jitter.campaign.plan import sample_values
    from mbs_jitter.config.campaign import CampaignConfig

    cfg = CampaignConfig.model_validate({"from_uncertainty": True, "samples": int(n), "plan": "lhs",
                                         "seed": int(seed), "metric": "fast"})
    cfg = _with_box(scenario, cfg)
    return ({},) + tuple(sample_values(cfg, i) for i in range(n))


def _with_box(scenario, cfg):
    from mbs_jitter.campaign.tables import uncertainty_parameters

    params = uncertainty_parameters(scenario)
    return type(cfg).model_validate({**cfg.model_dump(), "parameters": params, "from_uncertainty": False})


_SPACECRAFT: dict[tuple[int, tuple], Any] = {}


def _spacecraft(scenario, values: Mapping[str, float]):
    """The spacecraft of one uncertainty sample, built once per process (keyed on the scenario object
    and the values)."""
    key = (id(scenario), tuple(sorted(values.items())))
    sc = _SPACECRAFT.get(key)
    if sc is None:
        from mbs_jitter.campaign.task import apply_parameters, apply_structure
        from mbs_jitter.scenario import build_spacecraft

        scen, _, _, _, tilt = apply_parameters(scenario, dict(values))
        sc = apply_structure(build_spacecraft(scen, tilt_deg=tilt), dict(values))
        if len(_SPACECRAFT) > 4096:
            _SPACECRAFT.clear()
        _SPACECRAFT[key] = (scenario, sc)   # the scenario held: its id is not reused while cached
        return sc
    return sc[1]


@functools.lru_cache(maxsize=64)
def _mirror_design(delay_ms: float, frame_rate_hz: float, camera: str, exposure_fraction: float):
    from mbs_jitter.fsm.design import synthesize_pi_per_delay
    from mbs_jitter.fsm.model import identified_parameters

    return synthesize_pi_per_delay(identified_parameters(), [delay_ms * 1e-3], frame_rate_hz=frame_rate_hz,
                                   camera_model=camera, exposure_fraction=exposure_fraction)[0]


def _mirror_ratio(mirror: Mapping[str, Any] | None, freqs_hz: np.ndarray) -> np.ndarray:
    if mirror is None:
        return np.ones(freqs_hz.shape)
    from mbs_jitter.fsm.design import line_rejection

    d = _mirror_design(mirror["delay_ms"], mirror["frame_rate_hz"], mirror["camera"], mirror["exposure_fraction"])
    return np.array([row["residual_ratio"] for row in line_rejection(d, [float(f) for f in freqs_hz])])


def evaluate_design(scenario, cfg: DesignConfig, samples, params: Mapping[str, float]) -> dict[str, Any]:
    """The robust screen, power and torque margin of one design (module docstring).

    Parameters
    ----------
    scenario : Scenario
        the validated scenario.
    cfg : DesignConfig
        the design table (the margins asked).
    samples : sequence of dict
        the uncertainty samples (:func:`uncertainty_samples`; the nominal ``{}`` first).
    params : Mapping[str, float]
        the design's values.

    Returns
    -------
    dict
        ``params``, ``power_W``, ``torque`` (:class:`~mbs_jitter.design.drive.TorqueMargin` as data),
        ``ape_rad`` / ``rpe_rad`` (the robust worst, worst axis), ``nominal_rpe_rad``, ``worst_sample``,
        ``rpe_margin``, ``ape_margin`` (``requirement / figure - 1``), ``mu``, ``mirror`` (0 or 1),
        ``feasible`` and ``violation`` (the constraints: each ``asked - margin``, <= 0 met), ``wall_s``.

    Raises
    ------
    mbs_jitter.config.sadm.SadmConfigError
        A point the drive model refuses (the search records it as failed).
    """
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1, user_api="blas"):
        return _evaluate(scenario, cfg, samples, params)


def _evaluate(scenario, cfg: DesignConfig, samples, params: Mapping[str, float]) -> dict[str, Any]:
    from mbs_jitter.budget.screen import command_lines, drive_model, drive_response, rpe_all_weight
    from mbs_jitter.design.drive import drive_power_W, torque_margin

    t0 = time.perf_counter()
    sadm0, _, budget = scenario.tables()
    sadm = design_sadm(sadm0, params)
    mirror = mirror_of(params, budget)
    freqs, amps = command_lines(sadm, sadm.mu, sadm.n_red)
    weight = rpe_all_weight(freqs, budget.window_s)
    ratio = _mirror_ratio(mirror, freqs)
    rpe = []
    ape = []
    for values in samples:
        h = np.abs(drive_response(drive_model(_spacecraft(scenario, values), sadm), freqs))
        rpe.append(float(np.max((amps * weight * ratio) @ h)))
        ape.append(float(np.max((amps * ratio) @ h)))
    worst = int(np.argmax(rpe))
    req_rpe, req_ape = float(budget.rpe_requirement_rad), float(budget.ape_requirement_rad)
    rpe_w, ape_w = rpe[worst], max(ape)
    rpe_margin = req_rpe / rpe_w - 1.0 if rpe_w > 0 else math.inf
    ape_margin = req_ape / ape_w - 1.0 if ape_w > 0 else math.inf
    tm = torque_margin(sadm)
    violation = {"rpe": cfg.rpe_margin - rpe_margin, "ape": cfg.ape_margin - ape_margin,
                 "torque": cfg.torque_margin - tm.margin}
    return {"params": dict(params), "power_W": drive_power_W(sadm), "torque": tm.to_dict(),
            "ape_rad": ape_w, "rpe_rad": rpe_w, "nominal_rpe_rad": rpe[0], "worst_sample": worst,
            "rpe_margin": rpe_margin, "ape_margin": ape_margin, "mu": int(sadm.mu), "n_red": float(sadm.n_red),
            "mirror": int(mirror is not None), "feasible": all(v <= 0 for v in violation.values()),
            "violation": violation, "wall_s": time.perf_counter() - t0}


@dataclass(frozen=True)
class DesignTask:
    """Picklable ``params -> record`` of one search (the scenario, the table and the samples bound).

    Attributes
    ----------
    scenario : Scenario
        the validated scenario.
    cfg : DesignConfig
        the design table.
    samples : tuple of dict
        the uncertainty samples (the nominal ``{}`` first).
    """

    scenario: Any
    cfg: DesignConfig
    samples: tuple

    def __call__(self, params: Mapping[str, float]) -> dict:
        return evaluate_design(self.scenario, self.cfg, self.samples, params)
