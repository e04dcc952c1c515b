"""The budget's time-domain cases with the sources: the SADM case and every other source added.

Every source's wrench history through the budget's closed loop
(:func:`mbs_jitter.budget.sources.time_domain.disturbance_responses`), added to the SADM case of
:func:`mbs_jitter.budget.closed_loop.simulate_case` (superposition: the structure and the
disturbance path are linear; the SADM and the PD saturation do not see the sources' motion).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Sequence, cast

import numpy as np

from mbs_jitter.budget.closed_loop import BudgetInputError, CaseResult, CaseSummary, settle_time, simulate_case
from mbs_jitter.budget.sources.response import AXES as _AXES
from mbs_jitter.budget.sources.response import wrench_response
from mbs_jitter.budget.sources.time_domain import disturbance_responses
from mbs_jitter.config.budget import AocsConfig, BudgetConfig
from mbs_jitter.config.sadm import SadmConfig
from mbs_jitter.pointing import pointing_metrics
from mbs_jitter.sources import SourceSet
from mbs_jitter.spacecraft import Spacecraft

__all__ = ["with_wheel_momentum", "SourcesCaseSummary", "SourcesCaseResult", "CaseSources", "case_sources",
           "simulate_case_with_sources", "source_selection"]


def _figures(t, att, budget: BudgetConfig, settle_s: float) -> dict:
    m = pointing_metrics(t, att, window_s=budget.window_s, settle_s=settle_s, convention=budget.convention,
                         axes=_AXES)
    return {"ape_max_rad": m.ape.max_rad(), "ape_rms_rad": m.ape.rms_rad(), "rpe_max_rad": m.rpe.max_rad(),
            "rpe_rms_rad": m.rpe.rms_rad()}



def with_wheel_momentum(scenario, sc: Spacecraft, sources: SourceSet) -> tuple[Spacecraft, np.ndarray, str]:
    """The spacecraft with the wheels' angular momentum on the hub, unless the scenario's ``[hub]`` gives one.

    Parameters
    ----------
    scenario : Scenario
        the validated scenario (its ``[hub] angular_momentum_N_m_s``, None when absent).
    sc : Spacecraft
        its spacecraft.
    sources : SourceSet
        its sources (the wheels at their speeds at t = 0).

    Returns
    -------
    (spacecraft, h, note) : tuple[Spacecraft, ndarray, str]
        the spacecraft used, its hub momentum (3,) N m s, and where that comes from.
    """
    from dataclasses import replace

    given = getattr(scenario.hub, "angular_momentum_N_m_s", None)
    h_wheels = sources.angular_momentum_N_m_s()
    if given is not None:
        h = np.asarray(given, float)
        note = ("[hub] angular_momentum_N_m_s of the scenario" +
                ("" if np.allclose(h, h_wheels, rtol=1e-6, atol=1e-9) else
                 f" (the wheels at their speeds hold {np.round(h_wheels, 6).tolist()} N m s)"))
        return sc, h, note
    if not sources.wheels:
        return sc, np.asarray(sc.hub.angular_momentum_N_m_s, float), "no wheel: the hub's own momentum"
    note = "the wheels at their speeds of the file: sum of I_p Omega a"
    # the scenario's "no embedded angular momentum" no longer holds: say where the hub's comes from
    kept = tuple(a for a in sc.assumptions if not a.startswith("no embedded angular momentum in the hub"))
    stated = kept + (f"hub angular momentum {[round(float(v), 6) for v in h_wheels]} N m s: {note}",)
    return (replace(sc, hub=replace(sc.hub, angular_momentum_N_m_s=h_wheels), assumptions=stated), h_wheels, note)


@dataclass(frozen=True)
class SourcesCaseSummary(CaseSummary):
    """A budget row with the per-source figures of its case (``contributions``, each source alone).

    The fields of :class:`~mbs_jitter.budget.closed_loop.CaseSummary`, then ``contributions``.

    Attributes
    ----------
    mu, n_red : int and float
        micro-step ratio and gearbox reduction.
    ape_max_rad, rpe_max_rad, rpe_rms_rad : PerAxis
        APE and RPE maxima and the RPE's RMS per axis, rad, the RPE under the budget's window
        convention ``convention`` (the one that decides ``rpe_ok``).
    ape_ok, rpe_ok : bool
        the maxima meet the requirements on the line-of-sight axes.
    complete : bool
        the whole duration was simulated.
    simulated_s : float
        the simulated time, s.
    wall_s : float
        wall-clock time of the run, s.
    file : str or None
        the case's results file, once written (None before, or without a report folder).
    convention : str
        the window convention of ``rpe_max_rad`` and ``rpe_ok``.
    rpe_max_rad_by_convention, rpe_rms_rad_by_convention : ByConvention or None
        RPE maximum and RMS per axis [rad] under each of :data:`mbs_jitter.pointing.CONVENTIONS`
        (None when not computed).
    contributions : dict[str, dict]
        source name -> its figures alone (``ape_max_rad``, ``ape_rms_rad``, ``rpe_max_rad``,
        ``rpe_rms_rad`` per axis, rad).
    """

    contributions: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """The row of :class:`~mbs_jitter.budget.closed_loop.CaseSummary` plus ``contributions`` per source.

        ``contributions_convention`` names the windows of the contributions' RPE (the case's
        ``convention``); ``contributions_rpe_rms_sum_of_squares_ratio`` is, per axis, the sum of the
        contributions' squared RPE RMS over the total's squared: the contributions do not add in
        variance (overlapping windows, a finite record, lines of different sources at one frequency),
        so it is not 1 in general.

        Returns
        -------
        dict
            the row, JSON-ready.
        """
        row = super().to_dict()
        total = row["rpe_rms_rad"]
        ratio = {a: (sum(c["rpe_rms_rad"][a] ** 2 for c in self.contributions.values()) / total[a] ** 2
                     if total[a] > 0.0 else None) for a in total}
        return {**row, "contributions": self.contributions, "contributions_convention": self.convention,
                "contributions_add_in_variance": False, "contributions_rpe_rms_sum_of_squares_ratio": ratio,
                "contributions_note": "each source alone on the case's record: APE and RPE maxima and RMS per axis "
                                      "under contributions_convention; they do not add up to the total's (the "
                                      "frequency-domain shares of the sources command do, in variance)"}


@dataclass(frozen=True)
class SourcesCaseResult(CaseResult):
    """A budget case with the sources' attitude added to the SADM's (superposition), and each source's figures.

    The fields of :class:`~mbs_jitter.budget.closed_loop.CaseResult`, then ``contributions``.

    Attributes
    ----------
    mu, n_red : int and float
        micro-step ratio and gearbox reduction.
    t_s : ndarray, shape (n + 1,)
        structure-step instants, s.
    att_rad : ndarray, shape (n + 1, 3)
        hub attitude (small angles about x_b, y_b, z_b), rad.
    t_store_s : ndarray, shape (n_s + 1,)
        storage instants, s.
    outputs : ndarray, shape (n_s + 1, 6 + 2 n_w)
        stored outputs (names ``output_names``).
    input_means : ndarray, shape (n_s, 6 + n_w)
        means over each storage interval (names ``input_names``).
    output_names, input_names : tuple[str, ...]
        column names.
    joints : tuple[str, ...]
        joint names.
    metrics : PointingMetrics
        APE/MPE/RPE statistics of the line of sight under the budget's convention, from the
        attitude at every structure step (not the stored record).
    requirements : Mapping[str, float]
        ``ape_rad`` and ``rpe_rad``.
    wall_s : float
        wall-clock time of the run, s.
    complete : bool
        False when the run was interrupted (then the histories end at ``t_s[-1]``).
    assumptions : Mapping[str, str | float | list | dict]
        what the result rests on (read-only mapping).
    rpe_by_convention : Mapping[str, MetricStatistics]
        convention -> RPE statistics (max, RMS; no percentiles) under each of
        :data:`mbs_jitter.pointing.CONVENTIONS`, same record (read-only mapping).
    contributions : dict[str, dict]
        source name -> its figures alone (``ape_max_rad``, ``ape_rms_rad``, ``rpe_max_rad``,
        ``rpe_rms_rad`` per axis, rad).
    """

    contributions: dict = field(default_factory=dict)

    def summary(self, los_axes: tuple[str, ...] = ("x", "y")) -> SourcesCaseSummary:
        """The case's row of the budget, with ``contributions``.

        Parameters
        ----------
        los_axes : tuple[str, ...], optional
            the line-of-sight axes the requirements apply to.

        Returns
        -------
        SourcesCaseSummary
            the row.
        """
        base = CaseResult.summary(self, los_axes)
        return SourcesCaseSummary(**{f.name: getattr(base, f.name) for f in fields(CaseSummary)},
                                  contributions=self.contributions)


@dataclass(frozen=True)
class CaseSources:
    """The disturbance sources of a budget's cases, resolved once from the scenario and the selection.

    Built by :func:`case_sources` in the process that starts a sweep and sent whole with its task
    (:class:`mbs_jitter.budget.study.SweepTables`): the workers do not read ``[sources]`` again.

    Attributes
    ----------
    sadm : bool
        the SADM drives are simulated (``"sadm"`` selected).
    selected : SourceSet
        the other sources selected (``"wheels"`` expanded to every wheel), in the file's order.
    every : SourceSet
        every source of the scenario: the wheels spin, their momentum on the hub, whether or not
        their disturbance is selected.
    """

    sadm: bool
    selected: SourceSet
    every: SourceSet

    @property
    def names(self) -> tuple[str, ...]:
        """The sources the cases add up: ``"sadm"`` when selected, then the others' names."""
        return ("sadm",) * self.sadm + self.selected.names

    def disturbances(self) -> str:
        """What disturbs the line of sight, in words (``"disturbances"`` of the cases' assumptions).

        Returns
        -------
        str
            ``"selected sources: "`` and their names.
        """
        return "selected sources: " + ", ".join(self.names)


def case_sources(scenario, select: Sequence[str]) -> CaseSources:
    """The sources named in ``select``, resolved against the scenario's ``[sources]``.

    Parameters
    ----------
    scenario : Scenario
        the validated scenario.
    select : sequence of str
        source names, ``"sadm"`` for the drives and ``"wheels"`` for every wheel (e.g. the
        names of :func:`source_selection`).

    Returns
    -------
    CaseSources
        the selection and every source of the scenario.

    Raises
    ------
    BudgetInputError
        An unknown source name.
    """
    from mbs_jitter.sources import source_set

    every = source_set(getattr(scenario, "sources", None))
    try:
        selected = every.select([n for n in select if n != "sadm"])
    except ValueError as exc:
        raise BudgetInputError(f"{exc} or 'sadm'") from None
    return CaseSources(sadm="sadm" in select, selected=selected, every=every)


def simulate_case_with_sources(scenario, sadm: SadmConfig, aocs: AocsConfig, budget: BudgetConfig, *, mu: int,
                               n_red: float, select: Sequence[str] | CaseSources, structure_dt_s: float | None = None,
                               progress=None, stop=None) -> SourcesCaseResult:
    """One case of the budget with the selected sources: the SADM case and every other source added.

    Parameters
    ----------
    scenario : Scenario
        the validated scenario (its spacecraft and ``[sources]``).
    sadm, aocs, budget : SadmConfig, AocsConfig and BudgetConfig
        the tables of the case (``budget`` with the case's duration and settling).
    mu, n_red : int and float
        the SADM case.
    select : sequence of str or CaseSources
        the sources resolved (:func:`case_sources`), or their names: ``"sadm"`` for the drives
        and ``"wheels"`` for every wheel.
    structure_dt_s : float or None, optional
        overrides the budget table's structure step, s.
    progress, stop : Callable[[float], None] and Callable[[], bool], or None, optional
        passed to the SADM case.

    Returns
    -------
    SourcesCaseResult
        Histories, metrics (the budget's convention and the RPE under each convention) of the total;
        ``contributions``: each source alone (``sadm`` included), APE/RPE maxima and RMS per axis.
        Without ``"sadm"`` the drives are not simulated: the joints' and rates' records are zero.

    Raises
    ------
    BudgetInputError
        An unknown source name.
    """
    import time as _time

    from mbs_jitter import signals as sg
    from mbs_jitter.budget.closed_loop import case_metrics
    from mbs_jitter.scenario import build_spacecraft

    t0 = _time.perf_counter()
    sources = select if isinstance(select, CaseSources) else case_sources(scenario, select)
    chosen = sources.selected
    # the wheels spin whether or not their disturbance is selected: the momentum of every wheel
    sc, h, h_note = with_wheel_momentum(scenario, build_spacecraft(scenario), sources.every)
    step = float(budget.structure_dt_s if structure_dt_s is None else structure_dt_s)
    budget = cast(BudgetConfig, budget.with_updates(structure_dt_s=step))
    assumptions: dict = {}
    if sources.sadm:
        case = simulate_case(sc, sadm, aocs, budget, mu=mu, n_red=n_red, progress=progress, stop=stop)
        t, att_sadm = np.asarray(case.t_s), np.asarray(case.att_rad)
        outputs, input_means = np.array(case.outputs), np.asarray(case.input_means)
        out_names, in_names, joints = case.output_names, case.input_names, case.joints
        assumptions.update(case.assumptions)
        complete = case.complete
    else:
        n = int(math.floor(budget.duration_s / step + 1e-9))
        t = step * np.arange(n + 1)
        att_sadm = np.zeros((n + 1, 3))
        joints = tuple(a.name for a in sc.joints)
        out_names = tuple(sg.ATTITUDE + sg.RATE) + sg.joint_outputs(joints)
        in_names = sg.cosim_inputs(joints)  # the SADM case's inputs, named as it names them
        n_store = int(round(budget.store_dt_s / step))
        ns = n // n_store
        outputs, input_means = np.zeros((ns + 1, len(out_names))), np.zeros((ns, len(in_names)))
        assumptions["sadm"] = "not simulated (--sources without sadm): joint, rate and torque records are zero"
        complete = True
    settle = settle_time(budget, float(t[-1]))
    contributions = {}
    if sources.sadm:
        contributions["sadm"] = _figures(t, att_sadm, budget, settle)
    total = att_sadm.copy()
    if len(chosen):
        resp = wrench_response(sc, sadm, aocs)
        for name, y in disturbance_responses(resp, chosen, step, t.size - 1).items():
            contributions[name] = _figures(t, y, budget, settle)
            total += y
        assumptions["sources"] = list(resp.assumptions) + list(chosen.assumptions()) + [
            "superposition: the sources' motion does not feed back on the SADM co-simulation or the PD's saturation"]
    assumptions["hub_angular_momentum_N_m_s"] = f"{np.round(h, 6).tolist()}: {h_note}"
    assumptions["disturbances"] = sources.disturbances()
    # the stored attitude columns follow the total (point values at the storage instants)
    n_store = int(round(budget.store_dt_s / step))
    rows = np.arange(outputs.shape[0]) * n_store
    for i in range(3):
        outputs[:, i] = total[rows, i]
    metrics, rpe_by = case_metrics(t, total, budget)
    return SourcesCaseResult(
        mu=int(mu), n_red=float(n_red), t_s=t, att_rad=total, t_store_s=budget.store_dt_s * np.arange(outputs.shape[0]),
        outputs=outputs, input_means=input_means, output_names=out_names, input_names=in_names, joints=joints,
        metrics=metrics, requirements={"ape_rad": budget.ape_requirement_rad, "rpe_rad": budget.rpe_requirement_rad},
        wall_s=_time.perf_counter() - t0, complete=complete, assumptions=assumptions, rpe_by_convention=rpe_by,
        contributions=contributions)


def source_selection(scenario, requested: Sequence[str] | None) -> tuple[str, ...] | None:
    """The sources a budget runs with: ``--sources`` checked against the scenario, or every source.

    Parameters
    ----------
    scenario : Scenario
        the validated scenario.
    requested : sequence of str or None
        names given (``"sadm"``, ``"wheels"``, a source of ``[sources]``), or None.

    Returns
    -------
    tuple or None
        None when nothing is asked and the scenario has no source beside the SADM (the budget
        as before); else the names, ``("sadm", <every source>)`` when nothing is asked.

    Raises
    ------
    BudgetInputError
        An empty selection or an unknown name (the message names ``--sources`` and the known names).
    """
    from mbs_jitter.sources import source_set

    everything = source_set(getattr(scenario, "sources", None))
    if requested is None:
        return None if len(everything) == 0 else ("sadm",) + everything.names
    names = tuple(str(n).strip() for n in requested)
    known = ("sadm", "wheels") + everything.names
    bad = [n for n in names if n not in known]
    if not names or bad:
        raise BudgetInputError(f"--sources = {','.join(names)!r}: " + (f"no source named {', '.join(map(repr, bad))}; "
                               if bad else "empty; ") + f"known: {', '.join(known)}")
    return tuple(dict.fromkeys(names))
