"""The ``hifi`` job: the Exudyn model against the linear model at tilts, and a nonlinear run with the SADM.

:func:`run_hifi` builds the scenario's spacecraft, linearises the Exudyn model at each comparison
tilt and compares it with the linear model, then (``duration_s > 0``) runs it with the SADM
co-simulation and the PD attitude control, and reduces the run to its pointing, the jitter
budget's and the replayed linear loop's, and the mirror-corrected line of sight
(:func:`mbs_jitter.hifi.study.hifi_study`). With ``out_dir`` it writes the report folder
(:func:`mbs_jitter.hifi.report.write_report`); the folder is checked before any work.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mbs_jitter.config.limits import MAX_ANGLE_DEG
from mbs_jitter.jobs._base import JobResult, OptionError, check_choice, check_number

__all__ = ["HifiOptions", "HifiResult", "run_hifi", "MAX_DURATION_S", "BODIES"]

#: the two paths to the flexible bodies (``--bodies``): the linear model's modal data, or the mesh
#: through Exudyn's FEM module (:mod:`mbs_jitter.hifi.mesh_path`)
BODIES = ("hybrid", "mesh")

#: fastest slew run, deg/s (the SADM model has no pull-out limit; 10 deg/s is 2400 times the nominal speed)
MAX_SLEW_RATE_DEG_S = 10.0
#: longest nonlinear run, s: an hour of simulated time (3.6e6 steps of 1 ms; the recorded modal
#: coordinates alone then take 0.8 GB)
MAX_DURATION_S = 3600.0


@dataclass(frozen=True)
class HifiOptions:
    """Options of :func:`run_hifi`.

    Attributes
    ----------
    duration_s : float
        nonlinear run length, s, in [0, 3600] (0: comparison only; else longer than two RPE windows).
    compare_tilts_deg : tuple[float, ...]
        tilts of the comparison, deg, each in [-360, 360], at least one.
    out_dir : Path or None
        folder of the report (table, PNG overlays, netCDF run), or None; checked at construction.
    bodies : str
        ``hybrid`` (the linear model's modal data, fast) or ``mesh`` (the wings from their mesh
        through Exudyn's FEM module; about a minute the first time, then from the disk cache).
    slew_rate_deg_s : float
        output speed of a slew run of the arrays, deg/s, in [0, 10] (0: no slew run).
    slew_deg : float
        angle of the slew run, deg, in (0, 360]; the run lasts ``slew_deg / slew_rate_deg_s``
        (at most an hour).
    overwrite : bool
        replace an ``out_dir`` that holds other files than an earlier hifi report, whole.
    """

    duration_s: float = 200.0
    compare_tilts_deg: tuple[float, ...] = (0.0, 30.0, 60.0, 90.0)
    out_dir: Path | None = None
    bodies: str = "hybrid"
    slew_rate_deg_s: float = 0.0
    slew_deg: float = 90.0
    overwrite: bool = False

    def __post_init__(self) -> None:
        check_choice("--bodies", self.bodies, BODIES)
        check_number("--slew-rate-deg-s", self.slew_rate_deg_s, low=0.0, high=MAX_SLEW_RATE_DEG_S, unit="deg/s")
        check_number("--slew-deg", self.slew_deg, low=0.0, high=MAX_ANGLE_DEG, unit="deg")
        if self.slew_rate_deg_s > 0.0:
            if self.slew_deg <= 0.0:
                raise OptionError("--slew-deg", self.slew_deg, f"an angle in (0, {MAX_ANGLE_DEG:g}] deg")
            if self.slew_deg / self.slew_rate_deg_s > MAX_DURATION_S:
                raise OptionError("--slew-rate-deg-s", self.slew_rate_deg_s,
                                  f"at least --slew-deg / {MAX_DURATION_S:g} s = {self.slew_deg / MAX_DURATION_S:g} deg/s "
                                  "(a slew run of at most an hour)")
        check_number("--duration-s", self.duration_s, low=0.0, high=MAX_DURATION_S, unit="s")
        tilts = tuple(self.compare_tilts_deg)
        if not tilts:
            raise OptionError("--compare-tilts", list(tilts),
                              f"a non-empty list of angles in [{-MAX_ANGLE_DEG:g}, {MAX_ANGLE_DEG:g}] deg")
        for t in tilts:
            check_number("--compare-tilts", t, low=-MAX_ANGLE_DEG, high=MAX_ANGLE_DEG, unit="deg")
        object.__setattr__(self, "compare_tilts_deg", tuple(float(t) for t in tilts))
        if self.out_dir is not None:
            from mbs_io import check_output

            check_output(self.out_dir, kind="dir", option="--out")


@dataclass(frozen=True)
class HifiResult(JobResult):
    """What :func:`run_hifi` computed.

    Attributes
    ----------
    study : HifiStudy
        the :class:`~mbs_jitter.hifi.study.HifiStudy` (comparison rows, run, pointing, assumptions).
    slew : SlewRun or None
        the :class:`~mbs_jitter.hifi.slew.SlewRun` against the budget, or None.
    sadm_table : str
        where the drive mechanism's values came from.
    written : tuple[str, ...]
        the report files written (empty without ``out_dir``).
    out_dir : str or None
        the report folder, or None.
    """

    study: Any
    sadm_table: str
    written: tuple[str, ...] = ()
    out_dir: str | None = None
    slew: Any = None

    @property
    def complete(self) -> bool:
        """False when the run was stopped before its end (the figures are those of the part computed)."""
        return self.study.run is None or bool(self.study.run.dataset.attrs["complete"])

    def to_dict(self) -> dict[str, Any]:
        """The JSON of ``mbs-jitter hifi --json``: the study's figures, ``sadm_table`` and (with a folder) ``written``.

        Returns
        -------
        dict
            the mapping the summary line names.
        """
        out = self.study.to_dict()
        out["sadm_table"] = self.sadm_table
        out["slew"] = None if self.slew is None else self.slew.to_dict()
        if self.out_dir is not None:
            out["written"] = list(self.written)
        return out


def run_hifi(scenario, options: HifiOptions = HifiOptions(), *, progress: Callable[[float], None] | None = None,
             stop: Callable[[], bool] | None = None) -> HifiResult:
    """Compare the linearised Exudyn model with the linear model, run it, and write the report.

    Parameters
    ----------
    scenario : Scenario
        the validated :class:`~mbs_jitter.scenario.Scenario`.
    options : HifiOptions, optional
        :class:`HifiOptions`.
    progress : Callable[[float], None] or None, optional
        optional callable(fraction of the run done).
    stop : Callable[[], bool] or None, optional
        optional callable polled during the run; True ends it there, and the figures and files are
        those of the part computed (Ctrl-C in the command line).

    Returns
    -------
    HifiResult
        the study, the slew run and the files written.

    Raises
    ------
    OptionError
        A run too short for the pointing metrics (before any work).
    mbs_jitter.errors.ModelError
        A spacecraft the model cannot be built for.
    mbs_jitter.errors.SimulationError
        A run stopped before two RPE windows, a diverged SADM, a step whose Newton iterations did not converge.
    """
    import numpy as np

    from mbs_jitter.hifi.study import N_WING_MODES, hifi_study
    from mbs_jitter.scenario import build_spacecraft

    sadm, aocs, budget = scenario.tables()
    if scenario.sources is not None and scenario.sources.names:
        # the Exudyn run carries the SADM torques only: refused rather than run without a declared source
        from mbs_jitter.errors import ScenarioError

        raise ScenarioError(f"{scenario.source}: [sources] declares disturbance sources beside the SADM, which the "
                            "Exudyn model does not apply; remove the [sources] table for hifi, or run "
                            "`mbs-jitter budget` (every source) on this scenario")
    if 0.0 < options.duration_s <= 2.0 * budget.window_s:
        raise OptionError("--duration-s", options.duration_s,
                          f"0 (comparison only) or longer than two RPE windows ({2.0 * budget.window_s:g} s, "
                          "[budget] window_s)")
    if options.out_dir is not None:  # the folder is this run's alone (refused before any work)
        from mbs_io import claim_folder

        claim_folder(options.out_dir, command="hifi", overwrite=options.overwrite)
    mesh = None
    if options.bodies == "mesh":
        from mbs_jitter.hifi.mesh_path import mesh_bodies

        mesh = mesh_bodies(scenario, N_WING_MODES)
        if not mesh.bodies:
            raise OptionError("--bodies", options.bodies, "'hybrid' for this scenario: no appendage has a wing "
                              "structure table ([appendages.<name>.structure] kind = \"wing\") to mesh")
    study = hifi_study(build_spacecraft(scenario), sadm, duration_s=float(options.duration_s),
                       tilts_deg=options.compare_tilts_deg, aocs=aocs, budget=budget, progress=progress, stop=stop,
                       mesh=mesh)
    sadm_table = "scenario [sadm]" if scenario.sadm is not None else "reference-case SadmConfig() (no [sadm] table)"
    slew = None
    if options.slew_rate_deg_s > 0.0:
        from mbs_jitter.hifi.compare import truncate_modes
        from mbs_jitter.hifi.slew import slew_run
        from mbs_jitter.hifi.study import N_FIXED_MODES

        sc = truncate_modes(build_spacecraft(scenario), N_WING_MODES, N_FIXED_MODES)
        t_s = options.slew_deg / options.slew_rate_deg_s
        tilt0 = float(np.degrees(next(iter(sc.tilts_rad().values()), 0.0)))
        # the budget at the tilts the run passes through while its metrics are taken (its second half)
        tilts = tuple(tilt0 + options.slew_deg * f for f in (0.5, 0.75, 1.0))
        slew = slew_run(sc, sadm, aocs, budget, omega_sa_deg_s=options.slew_rate_deg_s, duration_s=t_s,
                        budget_tilts_deg=tilts, bodies=None if mesh is None else mesh.bodies,
                        bodies_label=options.bodies,
                        label=f"slew of {options.slew_deg:g} deg at {options.slew_rate_deg_s:g} deg/s")
    written: tuple[str, ...] = ()
    if options.out_dir is not None:
        from mbs_jitter.hifi.report import write_report

        from mbs_io import seal_folder

        written = write_report(study, options.out_dir)
        seal_folder(options.out_dir, command="hifi")
    return HifiResult(study=study, sadm_table=sadm_table, written=written,
                      out_dir=None if options.out_dir is None else str(options.out_dir), slew=slew)
