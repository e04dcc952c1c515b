"""The LFT study of a scenario: build, check against the direct builder, robustness verdict.

What ``mbs-jitter lft`` reports (through :func:`mbs_jitter.jobs.lft.run_lft`). The robustness
analysis closes the PD attitude loop of the scenario (paper Eq. 14, drives free) on the LFT and
bounds mu over the whole parameter box (every tilt and the uncertain parameters): the smallest
destabilising perturbation found gives the lower bound (and the parameters), the D-G bound
(descent, then the LMI where needed) the upper bound; the mu sweep runs on the LFT of the
spacecraft with each appendage truncated to its first modes (stated), because the cost of the
bounds grows with the cube of the repetitions. Then the worst tilt for the stability margin
and for the RPE-weighted drive torque -> line-of-sight gain (all modes), with the parameters.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np

from mbs_jitter import linear, signals as sg
from mbs_jitter.aocs import PDAttitudeControl
from mbs_jitter.lft import analysis as an
from mbs_jitter.lft import robustness as rb
from mbs_jitter.config.uncertainty import UncertaintyConfig
from mbs_jitter.lft.spacecraft_lft import SpacecraftLFT, spacecraft_lft
from mbs_jitter.lft.uss import UncertainSystem
from mbs_jitter.spacecraft import Spacecraft

__all__ = ["LFTStudy", "run_lft_study", "max_eval_error", "closed_loop", "envelope", "truncated", "rpe_weight"]


def _rel_err(g1, g2) -> float:
    row = np.max(np.abs(g2), axis=(0, 2))
    col = np.max(np.abs(g2), axis=(0, 1))
    scale = np.sqrt(np.outer(row, col))
    scale[scale == 0] = 1.0
    return float(np.max(np.abs(g1 - g2) / scale[None]))


def max_eval_error(L: SpacecraftLFT, n: int = 10, seed: int = 0, omega_rad_s=None) -> float:
    """Largest relative difference between the LFT evaluated at ``n`` random parameter sets and the
    direct builder at the same values (acceleration-level inverse model responses, relative to
    sqrt(row scale x column scale), on 1e-3 .. 1e3 rad/s).

    Parameters
    ----------
    L : SpacecraftLFT
        the spacecraft's LFT.
    n : int, optional
        the number of random parameter sets.
    seed : int, optional
        random generator seed.
    omega_rad_s : array_like or None, optional
        the pulsations, rad/s (None: a log grid on 1e-3 .. 1e3 rad/s).

    Returns
    -------
    float
        the largest relative difference.
    """
    w = np.logspace(-3, 3, 61) if omega_rad_s is None else omega_rad_s
    acc = list(sg.MOTION) + [sg.joint_accel(a.name) for a in L.spacecraft.joints]
    worst = 0.0
    for vals in L.system.sample(n, seed=seed):
        e = L.system.evaluate(vals)
        d = L.direct_inverse_model(vals, positions=False)
        worst = max(worst, _rel_err(linear.frequency_response(e, w, outputs=acc),
                                    linear.frequency_response(d, w, outputs=acc)))
    return worst


def closed_loop(L: SpacecraftLFT, pd: PDAttitudeControl) -> UncertainSystem:
    """The PD attitude loop closed on the LFT (gains on the nominal spacecraft's static inertia).

    Parameters
    ----------
    L : SpacecraftLFT
        the spacecraft's LFT.
    pd : PDAttitudeControl
        the attitude control law.

    Returns
    -------
    UncertainSystem
        the closed loop.
    """
    K = UncertainSystem.from_ss(pd.controller(L.spacecraft))
    return L.system.feedback(K, sign=1.0)


def envelope(L: SpacecraftLFT, inputs, outputs, omega_rad_s, n_samples: int = 24, seed: int = 0,
             tilts_deg=(0.0, 45.0, 90.0, 135.0, 180.0)):
    """Largest singular value of a channel: per tilt (others nominal) and the envelope over random samples.

    Parameters
    ----------
    L : SpacecraftLFT
        the spacecraft's LFT.
    inputs, outputs : sequence[str]
        the channel's signals.
    omega_rad_s : array_like
        the pulsations, rad/s.
    n_samples : int, optional
        random parameter sets of the envelope.
    seed : int, optional
        random generator seed.
    tilts_deg : sequence[float], optional
        the tilts of the per-tilt curves, deg.

    Returns
    -------
    dict
        ``omega_rad_s``, ``per_tilt`` (tilt -> curve), ``low`` and ``high`` (the envelope),
        ``inputs``, ``outputs``.
    """
    w = np.asarray(omega_rad_s, float)

    def smax(sys):
        return np.linalg.svd(linear.frequency_response(sys, w, inputs, outputs), compute_uv=False)[:, 0]

    per_tilt = {}
    # the drives' tilt parameters only: a control moment gyro's gimbal (tau_<cmg>) keeps its angle
    cmgs = {f"tau_{a.name}" for a in L.spacecraft.appendages if a.is_cmg}
    tau_names = [k for k in L.parameters if k.startswith("tau") and k not in cmgs]
    for t in tilts_deg:
        vals = {k: float(np.tan(np.deg2rad(t) / 4.0)) for k in tau_names}
        per_tilt[t] = smax(L.system.evaluate(vals))
    samples = np.array([smax(L.system.evaluate(v)) for v in L.system.sample(n_samples, seed=seed)])
    return {"omega_rad_s": w, "per_tilt": per_tilt, "low": samples.min(axis=0), "high": samples.max(axis=0),
            "inputs": tuple(inputs), "outputs": tuple(outputs)}


def truncated(sc: Spacecraft, n: int) -> Spacecraft:
    """The spacecraft with each appendage's modal model truncated to its first ``n`` modes.

    Parameters
    ----------
    sc : Spacecraft
        the spacecraft.
    n : int
        the modes kept per appendage.

    Returns
    -------
    Spacecraft
        the truncated spacecraft.
    """
    apps = tuple(replace(a, modal=a.modal.truncated(min(n, a.modal.n_modes))) for a in sc.appendages)
    return replace(sc, appendages=apps)


_truncated = truncated  # former name, used by the benchmarks


rpe_weight = an.rpe_weight


@dataclass(frozen=True)
class LFTStudy:
    """The LFT of a scenario and the robustness verdict of its PD attitude loop (SI units; frequencies in Hz).

    Attributes
    ----------
    blocks_before, blocks_after : dict[str, int]
        repetitions of each parameter before and after reduction.
    parameters : dict[str, dict]
        each parameter's nominal, range, unit and description.
    n_states : int
        states of the LFT.
    build_s : float
        its build time, s.
    max_eval_error : float
        LFT against the direct builder (relative, see :func:`max_eval_error`).
    mu : MuResult
        the mu sweep (bounds over the refined grid).
    mu_modes_per_appendage : int
        modes kept per appendage in the mu sweep.
    destabilising : Destabilising or None
        the smallest destabilising perturbation found (None: none up to the search limit).
    max_scale : float
        the search limit of the destabilising perturbation, ``||delta||_inf``.
    centre_stable : bool
        the closed loop at the centre of the box (the nominal parameters) is stable.
    worst_stability : WorstTilt
        the worst tilt for the stability margin.
    worst_pointing : WorstTilt
        the worst tilt for the RPE-weighted drive torque -> att_y gain.
    worst_case : WorstCaseGain
        the largest unweighted peak gain of the same channel over the box.
    window_s : float
        the RPE window of the weight, s.
    assumptions : tuple of str
        the spacecraft's assumptions.
    lower_check : AxisCheck or None
        the sweep's largest lower bound (power iteration) built into the system: its pole on the axis.
    """

    blocks_before: dict[str, int]
    blocks_after: dict[str, int]
    parameters: dict[str, dict]
    n_states: int
    build_s: float
    max_eval_error: float
    mu: rb.MuResult
    mu_modes_per_appendage: int
    destabilising: an.Destabilising | None
    max_scale: float
    centre_stable: bool
    worst_stability: an.WorstTilt
    worst_pointing: an.WorstTilt
    worst_case: rb.WorstCaseGain
    window_s: float
    assumptions: tuple[str, ...] = field(default_factory=tuple)
    lower_check: an.AxisCheck | None = None

    @property
    def mu_peak_lower(self) -> float:
        """The lower bound of sup mu: the grid's, or 1 / the destabilising perturbation's size."""
        d = self.destabilising
        return max(self.mu.peak_lower, 1.0 / d.scale if d is not None else 0.0)

    def to_dict(self) -> dict:
        """The JSON of ``mbs-jitter lft --json``.

        Returns
        -------
        dict
            the study's figures, JSON-ready.
        """
        d = self.destabilising
        mu = self.mu
        from_destab = d is not None and 1.0 / d.scale >= mu.peak_lower
        low_freq = (d.frequency_hz if from_destab else float(mu.frequency_hz[int(np.argmax(mu.lower))]))
        low_params = d.values if from_destab else (self.lower_check.values if self.lower_check is not None else None)
        guaranteed = 1.0 / mu.peak_upper if mu.peak_upper > 0 else float("inf")

        def tilt(wt: an.WorstTilt) -> dict:
            return {"criterion": wt.criterion, "worst_tilt_deg": wt.worst_tilt_deg, "value": wt.value
                    if np.isfinite(wt.value) else None, "unit": wt.unit, "frequency_hz": wt.frequency_hz,
                    "parameters": wt.values, "tilts_deg": list(wt.tilts_deg),
                    "per_tilt": [v if np.isfinite(v) else None for v in wt.per_tilt]}

        return {
            "blocks": {k: {"before": self.blocks_before.get(k, 0), "after": v} for k, v in self.blocks_after.items()},
            "parameters": self.parameters,
            "n_states": self.n_states,
            "build_s": self.build_s,
            "max_eval_error": self.max_eval_error,
            "mu_peak_upper": mu.peak_upper,
            "mu_peak_lower": self.mu_peak_lower,
            "mu_peak_ratio": mu.peak_upper / self.mu_peak_lower if self.mu_peak_lower > 0 else None,
            "mu_peak_freq_hz": mu.peak_frequency_hz,
            "mu_peak_lower_freq_hz": low_freq,
            "mu_peak_lower_parameters": low_params,
            "mu_grid_points": int(mu.omega_rad_s.size),
            "mu_grid_initial_points": int(mu.initial_points),
            "mu_grid_hz": [float(mu.frequency_hz.min()), float(mu.frequency_hz.max())],
            "mu_upper_solver": mu.solver,
            "mu_upper_method": mu.peak_method,
            "mu_upper_methods_count": {m: sum(x == m for x in mu.methods) for m in sorted(set(mu.methods))},
            "mu_bnb": dict(mu.bnb) or None,
            "mu_lmi_solves": sum(m == "lmi" for m in mu.methods),
            "mu_modes_per_appendage": self.mu_modes_per_appendage,
            "mu_lower_power": (None if self.lower_check is None else {
                "mu_lower": self.lower_check.mu_lower, "frequency_hz": self.lower_check.frequency_hz,
                "perturbation_normalised": self.lower_check.deltas, "perturbation_values": self.lower_check.values,
                "pole_real_part_rad_s": self.lower_check.pole_real_part,
                "pole_imag_rad_s": self.lower_check.pole.imag,
                "pole_frequency_error_hz": self.lower_check.pole_frequency_error_hz}),
            "mu_sweep_timing_s": dict(mu.timing),
            "robust_stability_margin": {
                "guaranteed": guaranteed,
                "destabilising_found": d.scale if d is not None else None,
                "destabilising_parameters": d.deltas if d is not None else None,
                "destabilising_values": d.values if d is not None else None,
                "crossing_frequency_hz": d.frequency_hz if d is not None else None,
                "destabilising_tilt_deg": ({k: an.tilt_deg_from_tau(v) for k, v in d.values.items()
                                            if k == "tau" or k.startswith("tau_")} if d is not None else None),
                "pole_real_part_rad_s": d.pole_real_part if d is not None else None,
                "searched_to": self.max_scale,
                "centre_stable": self.centre_stable,
                "robustly_stable_on_box": bool(self.centre_stable and guaranteed > 1.0),
            },
            "worst_tilt": {"stability": tilt(self.worst_stability), "pointing": tilt(self.worst_pointing)},
            "worst_tilt_deg": {"stability": self.worst_stability.worst_tilt_deg,
                               "pointing": self.worst_pointing.worst_tilt_deg},
            "worst_case_gain": {"gain": self.worst_case.gain, "nominal_gain": self.worst_case.nominal_gain,
                                "frequency_hz": self.worst_case.frequency_hz, "parameters": self.worst_case.values,
                                "inputs": list(self.worst_case.inputs), "outputs": list(self.worst_case.outputs),
                                "units": "rad/(N m)"},
            "notes": list(mu.notes) + [
                "mu is of the closed PD attitude loop (drives free) over the normalised parameter box; "
                "robust stability margin = 1/sup mu: guaranteed = 1/(upper bound's peak on the grid); "
                "destabilising_found = ||delta||_inf of a perturbation checked to put a pole on the imaginary axis",
                "worst_tilt.pointing: largest resonance over frequency of |W_RPE(jw)| sigma_max(drive torque -> att_y), "
                f"rational RPE filter of window {self.window_s:g} s, all modes, from half the first flexible "
                "frequency to 100 Hz (below, the rigid body's 1/w rise is the same at every tilt); "
                "worst_tilt.stability on the mu model",
                "max_eval_error: LFT vs direct builder at random parameter values, relative to sqrt(row x column scale)",
            ],
            "assumptions": list(self.assumptions),
        }


def run_lft_study(sc: Spacecraft, cfg: UncertaintyConfig, pd: PDAttitudeControl, *, n_freq: int = 60,
                  mu_modes: int = 4, n_check: int = 10, seed: int = 0, refine_levels: int = 3,
                  max_lmi_solves: int = 10, target_ratio: float = 1.19, solver: str = "SCS",
                  n_tilts: int = 13, max_scale: float = 8.0, window_s: float = 0.1,
                  lmi_max_unknowns: int = an.LMI_MAX_UNKNOWNS, bnb_max_boxes: int = 20000, bnb_time_s: float | None = 300.0,
                  bnb_workers: int = 1, progress=None) -> tuple[LFTStudy, SpacecraftLFT]:
    """Build the LFT, check it, and give the robustness verdict of the PD attitude loop.

    Parameters
    ----------
    sc : Spacecraft
        the spacecraft.
    cfg : UncertaintyConfig
        its ``[uncertainty]`` table.
    pd : PDAttitudeControl
        the attitude control law.
    n_freq : int, optional
        initial frequency points of the mu sweep (0 and a log grid 0.01 rad/s .. 100 Hz).
    mu_modes : int, optional
        modes per appendage in the mu sweep.
    n_check : int, optional
        random parameter sets of the check against the direct builder.
    seed : int, optional
        random generator seed.
    refine_levels : int, optional
        bisections of the grid around each local maximum of the upper bound.
    max_lmi_solves : int, optional
        SDP solves allowed in the mu sweep.
    target_ratio : float, optional
        the upper bound to prove is this times the lower bound's peak.
    solver : str, optional
        SDP solver of the LMI.
    lmi_max_unknowns : int, optional
        largest ``sum n_k^2`` of the repeated scalars for which the LMI is solved.
    n_tilts : int, optional
        tilts of the worst-tilt searches, over [-180, 180] deg.
    max_scale : float, optional
        search limit of the destabilising perturbation, ``||delta||_inf``.
    window_s : float, optional
        RPE window of the pointing weight, s.
    bnb_max_boxes : int, optional
        the branch and bound over the parameter box at the points still above
        the target: sub-boxes allowed per point (0: not run).
    bnb_time_s : float or None, optional
        its wall time allowed per point, s.
    bnb_workers : int, optional
        processes of the branch and bound.
    progress : callable or None, optional
        called with a short message after each stage.

    Returns
    -------
    study : LFTStudy
        the verdict and its figures.
    lft : SpacecraftLFT
        the LFT it was computed on.
    """
    step = progress or (lambda msg: None)
    t0 = time.perf_counter()
    L = spacecraft_lft(sc, cfg)
    build_s = time.perf_counter() - t0
    step("LFT built")
    err = max_eval_error(L, n=n_check, seed=seed)
    step("checked against the direct builder")
    Lmu = spacecraft_lft(truncated(sc, mu_modes), cfg, positions="attitude")
    CL = closed_loop(Lmu, pd)
    centre_stable = an._abscissa(CL, {})[0] < 0
    destab = an.smallest_destabilising(CL, max_scale=max_scale, seed=seed)
    step("smallest destabilising perturbation" + (f": {destab.scale:.4g} x the box" if destab else ": none"))
    target = target_ratio / destab.scale if destab is not None else None
    w = np.concatenate([[0.0], np.logspace(-2, np.log10(2 * np.pi * 100.0), n_freq - 1)])
    extra = [2 * np.pi * destab.frequency_hz] if destab is not None else []
    mu = an.mu_sweep(CL, w, extra_omega_rad_s=extra, target=target, refine_levels=refine_levels, max_lmi_solves=max_lmi_solves,
                     solver=solver, seed=seed, lmi_max_unknowns=lmi_max_unknowns, bnb_max_boxes=bnb_max_boxes,
                     bnb_time_s=bnb_time_s, bnb_workers=bnb_workers, progress=step)
    tilts = np.linspace(-180.0, 180.0, n_tilts)
    ws = an.worst_tilt_stability(CL, tilts, max_scale=max_scale, seed=seed)
    step("worst tilt for the stability margin")
    CLfull = closed_loop(spacecraft_lft(sc, cfg, positions="attitude"), pd)
    ch_in = [sg.joint_torque(sc.joints[0].name)] if sc.joints else ["T_y"]
    # above the attitude loop's bandwidth (0.01 Hz): the static gain does not depend on the parameters
    wgrid = np.logspace(np.log10(2 * np.pi * 0.1), np.log10(2 * np.pi * 100.0), 300)
    wp = an.worst_tilt_gain(CLfull, ch_in, ["att_y"], an.pointing_band(CLfull), tilts, weight=rpe_weight(window_s),
                            name="RPE-weighted gain " + ch_in[0] + " -> att_y", unit="rad/(N m)", resonant=True)
    step("worst tilt for the RPE-weighted pointing gain")
    wu = an.worst_tilt_gain(CLfull, ch_in, ["att_y"], wgrid, tilts)
    nominal = an._weighted_peak(CLfull, {}, ch_in, ["att_y"], wgrid, np.ones_like)[0]
    wc = rb.WorstCaseGain(wu.value, wu.frequency_hz, dict(wu.values), nominal, tuple(ch_in), ("att_y",))
    step("worst-case gain")
    params = {k: {"nominal": p.nominal, "lower": p.lower, "upper": p.upper, "unit": p.unit, "description": p.description}
              for k, p in L.parameters.items()}
    study = LFTStudy(L.repetitions_before, L.repetitions_after, params, L.system.n_states, build_s, err, mu,
                     mu_modes, destab, max_scale, centre_stable, ws, wp, wc, window_s, sc.all_assumptions(),
                     an.axis_check(CL, mu))
    return study, L
