"""The high-fidelity study of a spacecraft: comparison at tilts, nonlinear run, pointing, mirror.

:func:`hifi_study` is what the ``hifi`` job (:mod:`mbs_jitter.jobs.hifi`) runs; it returns data
(:class:`HifiStudy`); :mod:`mbs_jitter.hifi.report` writes the files.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from mbs_jitter.fsm.correction import correct_line_of_sight
from mbs_jitter.hifi.analysis import (LINEAR_REFERENCE_LABEL, PointingSummary, budget_reference, linear_reference,
                                      pd_from_aocs, pointing_summary, summary_of_metrics, with_gear_inertia)
from mbs_jitter.hifi.compare import ComparisonRow, compare_at_tilt, truncate_modes
from mbs_jitter.hifi.mesh_path import run_model
from mbs_jitter.hifi.simulate import HifiRun, HifiRunConfig, simulate
from mbs_jitter.config.sadm import SadmConfig
from mbs_jitter.errors import SimulationError
from mbs_jitter.spacecraft import Spacecraft

__all__ = ["HifiStudy", "hifi_study", "settle_time_s", "N_WING_MODES", "N_FIXED_MODES", "HYBRID_DETAIL",
           "MESH_F_MAX_HZ"]

#: modes kept per wing and for the clamped appendages (the issue's reference case)
N_WING_MODES = 10
N_FIXED_MODES = 4
#: what the hybrid-data path is, in every result that ran it
HYBRID_DETAIL = ("every appendage an FFRF body fed the linear model's own modal data (mode stiffness diag(omega^2), "
                 "participation factors as first-order invariants, second-order invariants zero): checks the "
                 "assembly and the joints, not the structural model or the reduction")
#: highest frequency of the mesh path's FRF comparison, Hz
MESH_F_MAX_HZ = 100.0


def settle_time_s(duration_s: float) -> float:
    """The metrics' settling time: 100 s (pointing default) or half the run if it is shorter than 200 s.

    Parameters
    ----------
    duration_s : float
        the run's length, s.

    Returns
    -------
    float
        the settling time, s.
    """
    return min(100.0, 0.5 * float(duration_s))


@dataclass(frozen=True)
class HifiStudy:
    """Results of :func:`hifi_study`.

    Attributes
    ----------
    comparison : tuple of ComparisonRow
        one row per tilt.
    run : HifiRun or None
        the nonlinear run (None when ``duration_s`` is 0).
    hifi, linear, fsm : PointingSummary or None
        pointing of the nonlinear line of sight, of the linear closed-loop
        reference (replayed SADM torques), and of the nonlinear line of sight corrected by the mirror.
    budget : PointingSummary or None
        pointing of the linear jitter budget's closed loop for the same case.
    linear_label : str
        what the linear reference is.
    fsm_los : tuple or None
        (time (m,), corrected line of sight (m, 2)) or None.
    assumptions : tuple of str
        everything the figures rest on.
    bodies : str
        the path to the Exudyn model's flexible bodies (``hybrid`` or ``mesh``).
    bodies_detail : str
        which appendage took which body, and from what.
    """

    comparison: tuple[ComparisonRow, ...]
    run: HifiRun | None
    hifi: PointingSummary | None
    linear: PointingSummary | None
    fsm: PointingSummary | None
    budget: PointingSummary | None
    linear_label: str
    fsm_los: tuple | None
    assumptions: tuple[str, ...]
    bodies: str = "hybrid"
    bodies_detail: str = ""

    def to_dict(self) -> dict[str, Any]:
        """The figures of ``mbs-jitter hifi --json`` (JSON-ready): the same as :meth:`figures`.

        Returns
        -------
        dict[str, object]
            the figures.
        """
        return self.figures()

    def figures(self) -> dict:
        """The CLI figures (JSON-ready).

        Returns
        -------
        dict
            the comparison rows, the run's pointing and the assumptions, JSON-ready.
        """
        out = {"bodies": self.bodies, "bodies_detail": self.bodies_detail,
               "comparison": [r.to_dict() for r in self.comparison]}
        if self.run is not None:
            ape = max(self.hifi.ape_max_rad.values())
            rpe = max(self.hifi.rpe_max_rad.values())
            ape_l = max(self.linear.ape_max_rad.values())
            rpe_l = max(self.linear.rpe_max_rad.values())
            ape_b = max(self.budget.ape_max_rad.values())
            rpe_b = max(self.budget.rpe_max_rad.values())
            out.update({
                "ape_max_rad": ape, "rpe_max_rad": rpe,
                "ape_max_rad_budget": ape_b, "rpe_max_rad_budget": rpe_b,
                "ape_rel_diff_budget": abs(ape - ape_b) / ape_b, "rpe_rel_diff_budget": abs(rpe - rpe_b) / rpe_b,
                "budget_reference": self.budget.label,
                "ape_max_rad_linear": ape_l, "rpe_max_rad_linear": rpe_l,
                "ape_rel_diff": abs(ape - ape_l) / ape_l, "rpe_rel_diff": abs(rpe - rpe_l) / rpe_l,
                "linear_reference": self.linear_label,
                "ape_max_rad_fsm": max(self.fsm.ape_max_rad.values()) if self.fsm else None,
                "rpe_max_rad_fsm": max(self.fsm.rpe_max_rad.values()) if self.fsm else None,
                "real_time_factor": self.run.real_time_factor,
                "real_time_factor_cpu": self.run.real_time_factor_cpu,
                "wall_s": self.run.wall_s, "wall_prestep_s": self.run.wall_prestep_s, "cpu_s": self.run.cpu_s,
                "solver_times_s": dict(self.run.solver_times_s),
                "newton_iterations_per_step": self.run.newton_per_step, "jacobians": self.run.jacobians,
                "duration_s": float(self.run.dataset.attrs["duration_s"]),
                "settle_s": self.hifi.settle_s,
            })
        else:
            out.update({"ape_max_rad": None, "rpe_max_rad": None, "real_time_factor": None, "real_time_factor_cpu": None})
        return out


def hifi_study(sc: Spacecraft, sadm: SadmConfig, *, duration_s: float, tilts_deg=(0.0, 30.0, 60.0, 90.0),
               aocs=None, budget=None, n_wing_modes: int | None = N_WING_MODES,
               n_fixed_modes: int | None = N_FIXED_MODES, fsm_delay_s: float = 1e-3, progress=None,
               stop=None, mesh=None) -> HifiStudy:
    """Compare the linearised Exudyn model with the linear model at ``tilts_deg``, then run it.

    Parameters
    ----------
    sc : Spacecraft
        the scenario's spacecraft (joints at the run's initial tilt).
    sadm : SadmConfig
        the drive mechanism.
    duration_s : float
        nonlinear run length, s (0: comparison only).
    tilts_deg : sequence[float], optional
        tilts of the comparison, deg.
    aocs : AocsConfig or None, optional
        the scenario's ``[aocs]`` table (None: its reference values); the run's PD uses its law.
    budget : BudgetConfig or None, optional
        the scenario's ``[budget]`` table (None: its reference values); the run's metrics use
        its window and convention.
    n_wing_modes, n_fixed_modes : int or None, optional
        modes kept on revolute and on clamped appendages (None: all).
    fsm_delay_s : float, optional
        camera delay of the mirror loop, s.
    progress : callable or None, optional
        ``progress(fraction)`` called during the run.
    stop : callable or None, optional
        polled during the run; True ends it early, and the figures are those
        of the part computed (its length sets the settling time and the budget case's length).
    mesh : MeshBodies or None, optional
        the Exudyn model's wings from their
        mesh (the mesh path; its comparison includes the hub torques, up to 100 Hz); None: the
        hybrid-data path (the bodies fed the linear model's own modal data).

    Returns
    -------
    HifiStudy
        the comparison rows and, with ``duration_s > 0``, the run and its pointing.
    """
    from mbs_jitter.config.budget import AocsConfig, BudgetConfig

    aocs = AocsConfig() if aocs is None else aocs
    budget = BudgetConfig() if budget is None else budget
    pd = pd_from_aocs(aocs)
    s = truncate_modes(sc, n_wing_modes, n_fixed_modes)
    if mesh is None:
        path, detail, bodies = "hybrid", HYBRID_DETAIL, None
        rows = tuple(compare_at_tilt(s, float(t)) for t in tilts_deg)
    else:
        path, detail, bodies = "mesh", mesh.label(), dict(mesh.bodies)
        rows = tuple(compare_at_tilt(s, float(t), f_max_hz=MESH_F_MAX_HZ, bodies=bodies, bodies_label="mesh",
                                     hub_torques=True) for t in tilts_deg)
    assumptions = [f"flexible bodies: {path} path ({detail})",
                   f"modes kept: {n_wing_modes} per revolute appendage, {n_fixed_modes} per clamped one "
                   "(the same on both sides of the comparison)"]
    if duration_s <= 0:
        return HifiStudy(rows, None, None, None, None, None, LINEAR_REFERENCE_LABEL, None, tuple(assumptions),
                         path, detail)
    # the PD at the budget's control rate (digital, zero-order hold), so that both runs differ in the structure
    # and the coupling only
    pd_every = max(1, int(round(1.0 / (aocs.control_rate_hz * 1e-3))))
    model = None if bodies is None else run_model(s, sadm.j_gear_kg_m2, bodies)
    run = simulate(s, HifiRunConfig(duration_s=duration_s, pd_every=pd_every), sadm, pd, model=model,
                   progress=progress, stop=stop)
    run.dataset.attrs["flexible_bodies"] = f"{path} path ({detail})"
    t, los = run.line_of_sight()
    done_s = float(run.dataset.attrs["duration_s"])
    if done_s <= 2 * budget.window_s:
        raise SimulationError(f"the run was stopped at {done_s:g} s, too short for the pointing metrics")
    duration_s = done_s
    settle = settle_time_s(duration_s)
    kw = {"settle_s": settle, "window_s": budget.window_s, "convention": budget.convention}
    hifi = pointing_summary(t, los, label="Exudyn nonlinear run", **kw)
    lin_los = linear_reference(with_gear_inertia(s, sadm.j_gear_kg_m2), run.dataset, pd)
    lin = pointing_summary(t, lin_los, label=LINEAR_REFERENCE_LABEL, **kw)
    bud = budget_reference(s, sadm, aocs, budget, duration_s=duration_s, settle_s=settle)
    # the mirror loop is switched on at half the settling time, so that its own transient is over
    # when the statistics start (mbs_jitter.fsm.correction: the budget's and the fsm command's loop)
    on = 0.5 * settle
    (corr,) = correct_line_of_sight(t, los, [fsm_delay_s], ape_requirement_rad=budget.ape_requirement_rad,
                                    rpe_requirement_rad=budget.rpe_requirement_rad, window_s=budget.window_s,
                                    convention=budget.convention, switch_on_s=on, loop_settle_s=settle - on,
                                    switch_on_name="mirror switch-on (half the settling time)",
                                    frame_rate_hz=budget.fsm_frame_rate_hz, camera_model=budget.fsm_camera,
                                    exposure_fraction=budget.fsm_exposure_fraction)
    fsm_res = corr.loop
    fsm = summary_of_metrics(corr.metrics, settle_s=settle, window_s=budget.window_s,
                             label=f"Exudyn run with the mirror loop (CCD delay {fsm_delay_s:g} s, on at {on:g} s)")
    assumptions += list(run.dataset.attrs["assumptions"])
    if not run.dataset.attrs["complete"]:
        assumptions.append(f"the run was interrupted at {done_s:g} s: figures of the part computed")
    assumptions.append(f"pointing metrics after {settle:g} s (window {budget.window_s:g} s, convention "
                       f"{budget.convention!r}); mirror loop switched on at {0.5 * settle:g} s")
    assumptions.append(f"PD digital at {aocs.control_rate_hz:g} Hz ([aocs] control_rate_hz) in the run as in the budget")
    return HifiStudy(rows, run, hifi, lin, fsm, bud, LINEAR_REFERENCE_LABEL, (fsm_res.t_s, fsm_res.los_rad, lin_los),
                     tuple(dict.fromkeys(assumptions)), path, detail)
