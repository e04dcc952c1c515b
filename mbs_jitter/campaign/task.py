"""The task of one campaign sample: the scenario with the sample's parameters, then its budget.

:func:`evaluate_sample` is a pure function of (validated scenario, campaign table, sample
index): the parameters come from the plan (:mod:`mbs_jitter.campaign.plan`), the simulation is
deterministic, so a sample gives the same result on any worker and in any order. The scenario
travels with the task (a :class:`~mbs_jitter.scenario.Scenario` pickles in a few kB); no file
is read again on the workers.

Figures of merit per axis (``ape_rad``, ``rpe_rad``, compared with the requirements):
``time`` metric (the default): the maxima of the closed-loop time-domain budget
(:func:`mbs_jitter.budget.closed_loop.simulate_case`) over the table's ``time_duration_s`` after
``time_settle_s`` (unset: the scenario's ``[budget]`` ``duration_s`` and ``settle_s``), on the
RPE window convention of :func:`sample_convention` (the ``[budget]`` table's when the scenario
gives one, else :data:`mbs_jitter.pointing.DEFAULT_CONVENTION`); ``fast`` metric: 3 x the RMS of the frequency-domain budget
(:func:`mbs_jitter.budget.frequency.frequency_budget`; the 99.73 % level of a Gaussian error, an
assumption; a screen whose error the campaign measures on its own worst and borderline samples,
:mod:`mbs_jitter.campaign.screen`); ``both``: the time domain's, the fast one kept under ``fast``.
With the mirror stage (:mod:`mbs_jitter.campaign.mirror`) the record also holds ``fsm``: the
corrected line of sight's maxima with the sample's PI design.

The drive of every sample runs the table's ``fidelity`` (:func:`sample_sadm`; by default
:data:`mbs_jitter.config.campaign.DEFAULT_SAMPLE_FIDELITY`, the fast level), in the time-domain
closed loop and in the fast metric's rigid-load run alike; the record says which (``fidelity``).
The task carries the table, so the fidelity reaches every worker with it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from mbs_jitter.campaign.plan import parameter_names, plan_values, sample_values
from mbs_jitter.config.campaign import CampaignConfig, appendage_parameter, parameter_kind
from mbs_jitter.errors import InputError, SimulationError

__all__ = ["apply_parameters", "apply_structure", "evaluate_sample", "sample_convention", "sample_sadm", "SampleTask",
           "GAUSSIAN_FACTOR"]

GAUSSIAN_FACTOR = 3.0  # RMS -> 99.73 % level of a Gaussian error (assumption of the frequency metric)


def sample_convention(scenario) -> str:
    """The RPE window convention of the samples: the ``[budget]`` table's ``convention`` when the
    scenario file gives it, else the project's default (:data:`mbs_jitter.pointing.DEFAULT_CONVENTION`).

    Parameters
    ----------
    scenario : Scenario
        the validated scenario.

    Returns
    -------
    str
        the convention's name.
    """
    from mbs_jitter.pointing import DEFAULT_CONVENTION

    if scenario.budget is not None and "convention" in scenario.budget.model_fields_set:
        return str(scenario.budget.convention)
    return str(DEFAULT_CONVENTION)


def sample_sadm(sadm, cfg: CampaignConfig):
    """The sample's ``[sadm]`` table on the campaign's drive fidelity (``cfg.fidelity``).

    Parameters
    ----------
    sadm : SadmConfig
        the sample's drive table (the scenario's, with the sample's parameters).
    cfg : CampaignConfig
        the campaign table.

    Returns
    -------
    SadmConfig
        ``sadm`` itself when it already has that fidelity, else a copy with it.
    """
    return sadm if sadm.fidelity == cfg.fidelity else sadm.with_updates(fidelity=cfg.fidelity)


def apply_parameters(scenario, values: dict[str, float]):
    """``(scenario, sadm, aocs, budget, tilt_deg)`` with the sample's table and hub values applied.

    ``tilt_deg`` is None when no tilt is a campaign parameter (the scenario's joint tilts then
    hold), else a mapping appendage -> tilt (deg) of the revolute joints the sample sets (``tilt_deg``
    for every one, ``tilt_deg.<appendage>`` overriding it). The appendages' parameters are applied
    to the built spacecraft by :func:`apply_structure`.

    Parameters
    ----------
    scenario : Scenario
        the validated scenario.
    values : dict[str, float]
        the sample's parameter values.

    Returns
    -------
    tuple
        ``(scenario, sadm, aocs, budget, tilt_deg)``: the :class:`~mbs_jitter.scenario.Scenario`,
        the ``SadmConfig``, ``AocsConfig`` and ``BudgetConfig`` tables, and the tilts
        (dict of str to float, or None).
    """

    sadm, aocs, budget = scenario.tables()
    tilt: dict[str, float] | None = None
    s_up: dict[str, Any] = {}
    a_up: dict[str, Any] = {}
    hub: dict[str, Any] = {}
    revolute = [n for n, a in scenario.appendages.items() if getattr(a.joint, "tilt_deg", None) is not None]
    for name in sorted(values, key=lambda n: (n != "tilt_deg", n)):  # the common tilt first, per-wing ones over it
        v = values[name]
        kind = parameter_kind(name)
        if kind == "tilt":
            tilt = {} if tilt is None else tilt
            if name == "tilt_deg":
                tilt.update({n: float(v) for n in revolute})
            else:
                tilt[name.split(".", 1)[1]] = float(v)
        elif kind == "hub":
            if name == "hub.inertia_scale":
                hub["inertia_kg_m2"] = (np.asarray(scenario.hub.inertia_kg_m2, float) * float(v)).tolist()
            else:
                hub["mass_kg"] = float(scenario.hub.mass_kg) * float(v)
        elif kind in ("sadm", "aocs"):
            table = sadm if kind == "sadm" else aocs
            field = name.split(".", 1)[1]
            ann = type(table).model_fields[field].annotation
            val = int(round(v)) if ann is int else float(v)
            (s_up if kind == "sadm" else a_up)[field] = val
    if hub:
        scenario = scenario.model_copy(update={"hub": scenario.hub.model_copy(update=hub)})
    if s_up:
        sadm = sadm.with_updates(**s_up)
    if a_up:
        aocs = type(aocs).model_validate({**aocs.model_dump(), **a_up})
    return scenario, sadm, aocs, budget, tilt


def apply_structure(sc, values: dict[str, float]):
    """The spacecraft with the sample's appendage parameters applied (``appendages.<name>.<quantity>``).

    Frequencies and damping ratios are scaled (a mode group ``.<i>-<j>`` scales modes i to j,
    numbered from 1 by increasing frequency; groups multiply where they overlap), the mass
    distribution by k (D_P -> k D_P, L_P -> sqrt(k) L_P: the same shapes and frequencies on a denser
    body, as :meth:`mbs_jitter.lft.spacecraft_lft.SpacecraftLFT.build`), the interface point moved
    by the offsets (m, hub frame).

    Parameters
    ----------
    sc : Spacecraft
        the spacecraft built from the sample's scenario.
    values : dict[str, float]
        the sample's parameter values; those not of an appendage are ignored.

    Returns
    -------
    Spacecraft
        ``sc`` itself when no appendage parameter is given, else a copy with them applied.

    Raises
    ------
    mbs_jitter.errors.InputError
        A mode group beyond the appendage's modes, or a scale that is not positive.
    """
    from dataclasses import replace

    from structures.hybrid import CantileverHybridModel

    mods: dict[str, list[tuple[str, tuple[int, int] | None, float]]] = {}
    for name, v in values.items():
        parsed = appendage_parameter(name)
        if parsed is not None:
            mods.setdefault(parsed[0], []).append((parsed[1], parsed[2], float(v)))
    if not mods:
        return sc
    apps = []
    for a in sc.appendages:
        if a.name not in mods:
            apps.append(a)
            continue
        m = a.modal
        n = m.omega_rad_s.size
        f = np.ones(n)
        z = np.ones(n)
        k = 1.0
        P = np.array(a.attachment_m, float)
        for qty, modes, v in mods[a.name]:
            if qty.endswith("_scale") and not v > 0:
                raise InputError(f"appendages.{a.name}.{qty} = {v:g}: a scale factor must be > 0")
            if modes is not None and modes[1] > n:
                raise InputError(f"appendages.{a.name}.{qty}.{modes[0]}-{modes[1]}: the appendage has {n} modes")
            sel = slice(None) if modes is None else slice(modes[0] - 1, modes[1])
            if qty == "frequency_scale":
                f[sel] *= v
            elif qty == "damping_scale":
                z[sel] *= v
            elif qty == "mass_scale":
                k *= v
            else:
                P["xyz".index(qty[len("attachment_")])] += v
        order = np.argsort(f * m.omega_rad_s, kind="stable")  # a mode group may move past another
        model = CantileverHybridModel(m.name, k * m.D_P, (np.sqrt(k) * m.L_P)[:, order], (f * m.omega_rad_s)[order],
                                      (z * m.zeta)[order], m.source,
                                      m.assumptions + ("modal data varied by a campaign sample",))
        apps.append(replace(a, modal=model, attachment_m=P))
    return replace(sc, appendages=tuple(apps))


def _fast(sc, st, kp, kv, sadm, budget, cfg: CampaignConfig, convention: str) -> dict:
    from mbs_jitter.budget.frequency import frequency_budget
    from mbs_jitter.sadm.simulate import simulate_rigid

    run_cfg = sadm.with_updates(duration_s=cfg.settle_s + cfg.record_s, n_wings=1)
    run = simulate_rigid(run_cfg)
    keep = run.time_s >= cfg.settle_s
    fb = frequency_budget(st, kp, kv, run_cfg, run.time_s[keep], run.signal("rotor_angle_rad")[keep],
                          window_s=budget.window_s, convention=convention)
    ape = fb.metrics.ape.rms_exact()
    rpe = fb.metrics.rpe.rms_exact()
    return {"ape_rms_rad": {a: float(ape[a]) for a in "xyz"}, "rpe_rms_rad": {a: float(rpe[a]) for a in "xyz"}}


def _check_finite(out: dict) -> None:
    bad = [f"{m}.{a}" for m in ("ape_rad", "rpe_rad") for a in "xyz" if not np.isfinite(out[m][a])]
    if "fsm" in out:
        bad += [f"fsm.{m}.{a}" for m in ("ape_max_rad", "rpe_max_rad") for a, v in out["fsm"][m].items()
                if not np.isfinite(v)]
    if bad:
        raise SimulationError(f"non-finite {', '.join(bad)}: the simulation diverged")


def evaluate_sample(scenario, cfg: CampaignConfig, index: int, *, values: dict[str, float] | None = None) -> dict:
    """Budget of sample ``index``: its ``parameters``, ``ape_rad``, ``rpe_rad`` per axis, details, ``wall_s``.

    Parameters
    ----------
    scenario : Scenario
        the validated :class:`~mbs_jitter.scenario.Scenario`.
    cfg : CampaignConfig
        the campaign table.
    index : int
        the sample (row of the plan).
    values : dict[str, float] or None, optional
        the sample's parameter values when already known (row ``index`` of the plan).

    Returns
    -------
    dict
        the sample's record: ``parameters``, ``metric``, ``fidelity`` (the drive's), ``ape_rad`` and
        ``rpe_rad`` per axis, the ``fast`` and/or ``time`` details (and ``fsm`` with the mirror stage),
        ``wall_s``.

    Raises
    ------
    mbs_jitter.errors.SimulationError
        When the budget is not finite (a diverged simulation), or the SADM kernel diverged
        (:class:`~mbs_jitter.sadm.simulate.SadmDivergenceError`).
    """
    from mbs_jitter.aocs import PDAttitudeControl
    from mbs_jitter.budget.closed_loop import discretise_structure, simulate_case, with_gear_inertia
    from mbs_jitter.scenario import build_spacecraft

    t0 = time.perf_counter()
    values = sample_values(cfg, index) if values is None else values
    scen, sadm, aocs, budget, tilt = apply_parameters(scenario, values)
    sadm = sample_sadm(sadm, cfg)
    sc = apply_structure(build_spacecraft(scen, tilt_deg=tilt), values)
    st = discretise_structure(with_gear_inertia(sc, sadm.j_gear_kg_m2), budget.structure_dt_s)
    kp, kv = PDAttitudeControl.from_config(aocs).gains(np.diag(sc.mass_properties().inertia_com_kg_m2))
    out: dict[str, Any] = {"parameters": values, "metric": cfg.metric, "fidelity": sadm.fidelity}
    convention = sample_convention(scenario)
    if cfg.metric in ("fast", "both"):
        f = _fast(sc, st, kp, kv, sadm, budget, cfg, convention)
        out["fast"] = f
        out["ape_rad"] = {a: GAUSSIAN_FACTOR * f["ape_rms_rad"][a] for a in "xyz"}
        out["rpe_rad"] = {a: GAUSSIAN_FACTOR * f["rpe_rms_rad"][a] for a in "xyz"}
    if cfg.metric in ("time", "both"):
        duration_s, settle_s = cfg.time_window(budget)
        b = budget.with_updates(duration_s=duration_s, settle_s=settle_s, convention=convention)
        case = simulate_case(sc, sadm, aocs, b, mu=sadm.mu, n_red=sadm.n_red, structure=st)
        out["time"] = {"ape_max_rad": dict(case.ape_max_rad), "rpe_max_rad": dict(case.rpe_max_rad),
                       "duration_s": duration_s, "settle_s": settle_s, "convention": b.convention}
        out["ape_rad"] = {a: float(case.ape_max_rad[a]) for a in "xyz"}
        out["rpe_rad"] = {a: float(case.rpe_max_rad[a]) for a in "xyz"}
        if cfg.mirror_on:
            from mbs_jitter.campaign.mirror import mirror_stage

            out["fsm"] = mirror_stage(cfg, b, values, case.t_s, case.att_rad, settle_s=settle_s,
                                      convention=b.convention)
    _check_finite(out)
    out["wall_s"] = time.perf_counter() - t0
    return out


@dataclass(frozen=True)
class SampleTask:
    """Picklable ``index -> record`` of one campaign (the validated scenario and the table bound).

    The plan is computed once per process that runs the task (not once per sample) and is not
    pickled with it.

    Attributes
    ----------
    scenario : Scenario
        the validated scenario.
    cfg : CampaignConfig
        the campaign table.
    """

    scenario: Any
    cfg: CampaignConfig

    def _plan(self) -> np.ndarray:
        plan = self.__dict__.get("_plan_values")
        if plan is None:
            plan = plan_values(self.cfg)
            object.__setattr__(self, "_plan_values", plan)
        return plan

    def __getstate__(self) -> dict:
        return {"scenario": self.scenario, "cfg": self.cfg}

    def __setstate__(self, state: dict) -> None:
        for k, v in state.items():
            object.__setattr__(self, k, v)

    def __call__(self, index: int) -> dict:
        if not (0 <= int(index) < self.cfg.samples):
            raise ValueError(f"sample index {index} outside 0 .. {self.cfg.samples - 1}")
        row = self._plan()[int(index)]
        values = {n: float(v) for n, v in zip(parameter_names(self.cfg), row)}
        return evaluate_sample(self.scenario, self.cfg, index, values=values)
