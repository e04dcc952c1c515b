"""The ``sources`` job (the command ``sources``, also named ``wheels``): the per-source budget and the wheel-speed sweep.

:func:`run_sources` takes the scenario's ``[sources]`` table (:mod:`mbs_jitter.config.sources`),
any kind of source (wheels, harmonic, broadband, a registered kind), builds the budget's closed
loop (:func:`mbs_jitter.budget.sources.wrench_response`) and gives:

- the frequency-domain budget per source at the wheels' speeds of the file (APE and RPE
  variances per axis, which add up to the total's; each line's wrench), when every source is
  stationary;
- the time-domain check of that budget: the sources simulated together through the same loop,
  RMS APE and RPE against the frequency domain;
- when the scenario has wheels, the speed sweep: every wheel at each speed, the line-of-sight
  RPE and the Campbell data, the speeds whose bound of the RPE maximum exceeds the requirement.

The hub carries the wheels' angular momentum at their speeds of the file (``sum I_p Omega a``)
unless the scenario's ``[hub] angular_momentum_N_m_s`` gives one; the sweep keeps that momentum
(its nutation, ``h / J`` rad/s, is far below the wheels' lines).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from mbs_io import to_jsonable
from mbs_jitter.config.limits import MAX_MU, MIN_MU
from mbs_jitter.jobs._base import JobResult, OptionError, check_number

__all__ = ["SourcesOptions", "SourcesResult", "run_sources", "DEFAULT_SPEEDS_RPM", "MAX_SPEEDS"]

#: the sweep when no speed is given: 100 to 4000 rpm by 25 rpm (plus the mode crossings)
DEFAULT_SPEEDS_RPM = tuple(float(v) for v in np.arange(100.0, 4000.0 + 1e-9, 25.0))
#: most speeds of a sweep
MAX_SPEEDS = 5000


@dataclass(frozen=True)
class SourcesOptions:
    """Options of :func:`run_sources`.

    Attributes
    ----------
    speeds_rpm : tuple[float, ...] or None
        wheel speeds of the sweep, each in (0, 20000] rpm (default :data:`DEFAULT_SPEEDS_RPM`).
    crossings : bool
        add the speeds where a harmonic meets a lightly damped mode of the loop.
    time_check : bool
        simulate the stationary sources and compare with the frequency domain.
    check_settle_s, check_record_s : float
        settling time and record of that check, s.
    sadm : bool
        add the SADMs to the frequency-domain budget (a rigid-load SADM run, when the
        spacecraft has revolute joints).
    sadm_mu : int or None
        the SADM's micro-step ratio there (default 16 when the ``[budget]`` sweep has it,
        else the sweep's finest), at the sweep's first reduction.
    plot_dir : Path or None
        folder of the PNG figures (``--plot``), checked when the options are made, before any
        computation; the job writes the figures there
        (:func:`mbs_jitter.budget.source_plots.write_report`).
    """

    speeds_rpm: tuple[float, ...] | None = None
    crossings: bool = True
    time_check: bool = True
    check_settle_s: float = 10.0
    check_record_s: float = 60.0
    sadm: bool = True
    sadm_mu: int | None = None
    plot_dir: Path | None = None

    def __post_init__(self) -> None:
        from mbs_jitter.config.sources import MAX_SPEED_RPM

        if self.plot_dir is not None:  # the folder checked before any computation
            from mbs_io import check_output

            check_output(self.plot_dir, kind="dir", option="--plot")
            object.__setattr__(self, "plot_dir", Path(self.plot_dir))

        if self.speeds_rpm is not None:
            sp = tuple(self.speeds_rpm)
            object.__setattr__(self, "speeds_rpm", sp)
            if not sp:
                raise OptionError("--speeds-rpm", "", "a non-empty list of speeds in (0, 20000] rpm")
            if len(sp) > MAX_SPEEDS:
                raise OptionError("--speeds-rpm", f"{len(sp)} speeds", f"at most {MAX_SPEEDS} speeds")
            for v in sp:
                check_number("--speeds-rpm", v, low=0.0, low_open=True, high=MAX_SPEED_RPM, unit="rpm")
        check_number("check_settle_s", self.check_settle_s, low=0.0, high=1e4, unit="s")
        check_number("check_record_s", self.check_record_s, low=1.0, high=1e4, unit="s")
        if self.sadm_mu is not None:
            check_number("--sadm-mu", self.sadm_mu, low=MIN_MU, high=MAX_MU, integer=True)


@dataclass(frozen=True)
class SourcesResult(JobResult):
    """The per-source budget and the wheel-speed sweep of a scenario (SI units; speeds in rpm).

    Attributes
    ----------
    scenario : dict
        the scenario's name and file.
    sources : dict
        name -> kind of every source.
    angular_momentum_N_m_s : dict
        the hub's embedded momentum used (3,), and where it comes from.
    budget : FrequencySourceBudget or None
        the per-source frequency-domain budget at the file's speeds, or None (a speed ramp).
    time_check : TimeCheck or None
        the time-domain check of ``budget``, or None.
    sweep : SpeedSweep or None
        the speed sweep, or None (no wheel).
    requirements : dict
        ``rpe_rad`` and ``ape_rad`` of the scenario's ``[budget]``.
    los_axes : tuple of str
        the line-of-sight axes of the scenario's ``[budget]``.
    wall_s : float
        time taken, s.
    assumptions : tuple of str
        what the results rest on.
    figures : tuple of str
        the PNG files written (``plot_dir``), in :meth:`to_dict` as ``figures``.
    """

    scenario: dict
    sources: dict
    angular_momentum_N_m_s: dict
    budget: Any
    time_check: Any
    sweep: Any
    requirements: dict
    wall_s: float
    assumptions: tuple[str, ...]
    los_axes: tuple[str, ...] = ("x", "y")
    figures: tuple[str, ...] = ()

    def rpe_met(self) -> bool | None:
        """Whether the total's bound of the RPE maximum meets the requirement on the line of sight (None without budget).

        Returns
        -------
        bool or None
            True when the bound meets ``requirements["rpe_rad"]`` on every axis of ``los_axes``.
        """
        if self.budget is None:
            return None
        return all(self.budget.rpe_peak_bound_rad[a] <= self.requirements["rpe_rad"] for a in self.los_axes)

    def to_dict(self) -> dict[str, Any]:
        """The JSON of ``mbs-jitter sources --json`` (and of ``wheels --json``, its other name).

        Returns
        -------
        dict[str, Any]
            the result, JSON-ready, with its units.
        """
        return to_jsonable({
            "scenario": self.scenario, "sources": self.sources, "angular_momentum_N_m_s": self.angular_momentum_N_m_s,
            "requirements": self.requirements,
            "budget": None if self.budget is None else self.budget.to_dict(),
            "rpe_requirement_met_by_bound": self.rpe_met(),
            "time_check": None if self.time_check is None else self.time_check.to_dict(),
            "sweep": None if self.sweep is None else self.sweep.to_dict(),
            "units": {"angle": "rad", "variance": "rad^2", "speed": "rpm", "frequency": "Hz", "time": "s",
                      "angular_momentum": "N m s"},
            "wall_s": self.wall_s, "assumptions": list(self.assumptions), "figures": list(self.figures)})


def run_sources(scenario, options: SourcesOptions | None = None) -> SourcesResult:
    """The per-source budget of ``scenario`` and, when it has wheels, the speed sweep.

    Parameters
    ----------
    scenario : Scenario
        the validated scenario (with a ``[sources]`` table).
    options : SourcesOptions or None, optional
        the job's options (default :class:`SourcesOptions`).

    Returns
    -------
    SourcesResult
        the budget, its time-domain check and the speed sweep.

    Raises
    ------
    mbs_jitter.budget.closed_loop.BudgetInputError
        No ``[sources]`` table, no source to budget, or an unstable loop.
    mbs_io.OutputWriteError
        A figure of ``options.plot_dir`` that cannot be written whole.
    """
    from mbs_jitter.budget.closed_loop import BudgetInputError
    from mbs_jitter.budget.sources import (frequency_source_budget, sadm_contribution, speed_sweep, time_domain_check,
                                           with_wheel_momentum, wrench_response)
    from mbs_jitter.scenario import build_spacecraft
    from mbs_jitter.sources import source_set

    options = options or SourcesOptions()
    t0 = time.perf_counter()
    cfg = getattr(scenario, "sources", None)
    if cfg is None:
        raise BudgetInputError(f"{scenario.source}: no [sources] table: the sources command budgets the disturbance "
                               "sources a scenario declares there (wheels, harmonic, broadband; see examples/wheels.toml)")
    sources = source_set(cfg)
    sadm, aocs, bcfg = scenario.tables()
    sc, h, h_note = with_wheel_momentum(scenario, build_spacecraft(scenario), sources)
    resp = wrench_response(sc, sadm, aocs)
    budget = check = None
    extra, sadm_note = [], "no SADM in the frequency-domain budget" + (
        "" if options.sadm else " (--no-sadm)") + ("" if sc.joints else ": the spacecraft has no revolute joint")
    if sources.stationary and options.sadm and sc.joints:
        mu = options.sadm_mu if options.sadm_mu is not None else (16 if 16 in bcfg.mu else max(bcfg.mu))
        extra.append(sadm_contribution(sc, sadm, aocs, bcfg, mu=mu, n_red=bcfg.n_red[0]))
        sadm_note = (f"SADM in the frequency-domain budget: mu = {mu}, N_red = {bcfg.n_red[0]:g}, a rigid-load run "
                     "(60 s start-up, 60 s record) through the linear drive train (mbs_jitter.budget.frequency); "
                     "not in the time-domain check")
    if sources.stationary:
        budget = frequency_source_budget(resp, sources, window_s=bcfg.window_s, extra=extra)
        if options.time_check:
            check = time_domain_check(resp, sources, budget, window_s=bcfg.window_s, settle_s=options.check_settle_s,
                                      record_s=options.check_record_s, dt_s=bcfg.structure_dt_s)
    speeds = DEFAULT_SPEEDS_RPM if options.speeds_rpm is None else options.speeds_rpm
    sweep = None
    if sources.wheels:
        sweep = speed_sweep(resp, sources, speeds, window_s=bcfg.window_s, requirement_rad=bcfg.rpe_requirement_rad,
                            los_axes=tuple(bcfg.los_axes), crossings=options.crossings)
        sweep_notes = [
            f"hub angular momentum {np.round(h, 6).tolist()} N m s: {h_note}; kept over the sweep",
            sadm_note,
            "speed sweep: every wheel at the same speed (signs of the file kept), the other sources as in the file "
            "(the SADM not included)",
            "speeds to avoid: the bound of the RPE maximum over every window (sum of the lines' peaks) above the "
            "requirement on a line-of-sight axis"]
    else:
        sweep_notes = [f"hub angular momentum {np.round(h, 6).tolist()} N m s: {h_note}", sadm_note,
                       "no wheel: no speed sweep"]
    assumptions = list(resp.assumptions) + list(sources.assumptions()) + sweep_notes + [
        f"[{t}] table absent: the reference case's values" for t in scenario.absent_tables()]
    if budget is None:
        assumptions.append("no frequency-domain budget at the file's speeds: a wheel's speed is not constant")
    result = SourcesResult(
        scenario={"name": scenario.name, "file": scenario.source},
        sources={**{n: sources.kind(n) for n in sources.names}, **({"sadm": "sadm"} if extra else {})},
        angular_momentum_N_m_s={"value": h.tolist(), "from": h_note},
        budget=budget, time_check=check, sweep=sweep,
        requirements={"rpe_rad": bcfg.rpe_requirement_rad, "ape_rad": bcfg.ape_requirement_rad,
                      "window_s": bcfg.window_s},
        wall_s=time.perf_counter() - t0, assumptions=tuple(assumptions), los_axes=tuple(bcfg.los_axes))
    if options.plot_dir is None:
        return result
    from mbs_jitter.budget.source_plots import write_report

    return replace(result, figures=tuple(write_report(result, options.plot_dir)))
