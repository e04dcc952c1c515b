"""The whole co-design: the search, its front, the candidates verified in the time domain, the recommendation.

:func:`run_design` runs (or resumes) every stage into one folder, on one cluster:

1. the search (:mod:`mbs_jitter.design.search`, ``OUT/search``): ``evaluations`` robust screens;
2. the front: the non-dominated feasible evaluations on the four objectives (power, minus the RPE
   margin, ``log2(mu)``, mirror); without a feasible one, the best point and by how much it misses
   (the smallest largest constraint violation) -- a result, not an error;
3. the candidates: the feasible evaluations in the order of the recommendation (no mirror first,
   then the smallest micro-step ratio, then the least power, then the largest RPE margin), the best
   of each micro-step ratio first (:func:`candidate_order`), the first ``verify`` distinct ones, each written as a scenario file (``OUT/candidates``) and
   verified in the time domain on it (:mod:`mbs_jitter.design.verify`, ``OUT/verify``);
4. the recommendation: the first candidate in that order that the time domain passes. A design the
   screen passes and the time domain fails is never recommended; every candidate's screen and
   time-domain figures are reported side by side (``screen_over_time_rpe``);
5. the micro-step ladder: the robust screen of every micro-step ratio of the space at N_red = 180
   with the scenario's own drive (the paper's question: the smallest ratio meeting the RPE), and
   the sensitivity of the RPE margin to each variable around the recommended design (each
   variable over its set, or its range's ends and middle, the others held). Both are evaluations
   of the same screen on the cluster, stored in ``OUT/extra``.
"""

from __future__ import annotations

import hashlib
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

from mbs_jitter.campaign.summary import ResultPart
from mbs_jitter.config.design import DesignConfig
from mbs_jitter.design.verify import CandidateCheck

__all__ = ["run_design", "DesignRun", "FrontPoint", "LadderStep", "Sensitivity", "pareto_front", "ranking_key",
           "candidate_order",
           "LADDER_N_RED", "STORE_FOLDERS", "is_design_store_file"]

#: the reduction of the micro-step ladder (the paper's N_red for its micro-step finding)
LADDER_N_RED = 180.0
#: the folders of the stores a design run resumes
STORE_FOLDERS = ("search", "verify", "extra")


def is_design_store_file(relative: str) -> bool:
    """A path in a design folder (``/``-separated) that belongs to one of its stores or candidate files.

    Parameters
    ----------
    relative : str
        the path relative to the design folder.

    Returns
    -------
    bool
        whether the design run resumes it (kept by the folder's claim).
    """
    from mbs_jitter.campaign.store import is_store_file

    head, _, rest = relative.partition("/")
    if head in ("search", "extra"):
        return is_store_file(rest)
    if head == "verify":
        sub, _, rest2 = rest.partition("/")
        return (sub == "nominal" or sub.startswith("candidate_")) and is_store_file(rest2)
    return head == "candidates" and rest.startswith("candidate_") and rest.endswith(".toml") and "/" not in rest


@dataclass(frozen=True)
class FrontPoint(ResultPart):
    """One evaluation of the search: the design and its screen's figures.

    Attributes
    ----------
    trial : int
        the search's trial number.
    params : dict
        the design's values by variable.
    power_W : float
        the drive's electrical power, every wing [W].
    rpe_margin, ape_margin : float
        ``requirement / figure - 1`` of the robust screen [-].
    torque_margin : float
        the ECSS torque margin of safety [-].
    rpe_rad : float
        the robust screen's RPE (worst sample, worst axis) [rad].
    mu : int
        the micro-step ratio.
    n_red : float
        the reduction.
    mirror : int
        1 with the mirror, else 0.
    feasible : bool
        every constraint met.
    violation : dict
        each constraint's ``asked - margin`` (<= 0 met).
    """

    trial: int
    params: dict
    power_W: float
    rpe_margin: float
    ape_margin: float
    torque_margin: float
    rpe_rad: float
    mu: int
    n_red: float
    mirror: int
    feasible: bool
    violation: dict

    @classmethod
    def of(cls, rec: Mapping[str, Any]) -> "FrontPoint":
        """The point of one ``ok`` record of the search.

        Parameters
        ----------
        rec : Mapping[str, Any]
            the stored record.

        Returns
        -------
        FrontPoint
            its point.
        """
        return cls(int(rec["index"]), dict(rec["params"]), float(rec["power_W"]), float(rec["rpe_margin"]),
                   float(rec["ape_margin"]), float(rec["torque"]["margin"]), float(rec["rpe_rad"]), int(rec["mu"]),
                   float(rec["n_red"]), int(rec["mirror"]), bool(rec["feasible"]), dict(rec["violation"]))


@dataclass(frozen=True)
class LadderStep(ResultPart):
    """The robust screen of one micro-step ratio at N_red = 180 with the scenario's drive.

    Attributes
    ----------
    mu : int
        the micro-step ratio.
    rpe_rad, nominal_rpe_rad : float
        the robust (worst sample) and the nominal screen's RPE, worst axis [rad].
    rpe_margin : float
        ``requirement / robust RPE - 1`` [-].
    met : bool
        the robust screen meets the RPE with the asked margin.
    nominal_met : bool
        the nominal screen meets it.
    """

    mu: int
    rpe_rad: float
    nominal_rpe_rad: float
    rpe_margin: float
    met: bool
    nominal_met: bool


@dataclass(frozen=True)
class Sensitivity(ResultPart):
    """The RPE margin and the power as one variable moves, the others at the recommended design.

    Attributes
    ----------
    variable : str
        the variable.
    values : tuple of float
        its values (its set, or its range's low, middle and high).
    rpe_margin : tuple of float or None
        the robust screen's RPE margin at each (None: the evaluation failed).
    power_W : tuple of float or None
        the drive's power at each [W].
    spread : float
        largest minus smallest margin (the variable's weight on the margin) [-].
    """

    variable: str
    values: tuple
    rpe_margin: tuple
    power_W: tuple
    spread: float


@dataclass(frozen=True)
class DesignRun(ResultPart):
    """A co-design run (or resumed) into its folder.

    Attributes
    ----------
    objectives : tuple of str
        the objectives, all minimised.
    constraints : dict
        each constraint in words.
    n_evaluations, n_ok, n_failed, n_feasible : int
        evaluations of the search: stored, ok, failed, meeting every constraint.
    front : tuple of FrontPoint
        the non-dominated feasible designs (each once), by power.
    best_infeasible : FrontPoint or None
        without a feasible evaluation: the one that misses least (its ``violation`` says by how much).
    candidates : tuple of CandidateCheck
        the candidates verified in the time domain, in the recommendation's order.
    recommended : CandidateCheck or None
        the first candidate the time domain passes (None: none did).
    recommendation : str
        why that design, or why none.
    mu_ladder : tuple of LadderStep
        the micro-step ladder at N_red = 180.
    smallest_mu_met : int or None
        the smallest ratio of the ladder meeting the RPE robustly (None: none).
    smallest_mu_met_nominal : int or None
        the smallest meeting it on the nominal case.
    sensitivity : tuple of Sensitivity
        the margin's sensitivity to each variable, by decreasing spread.
    computed_now, skipped_stored : int
        evaluations and time-domain runs computed by this run, and found stored.
    interrupted : bool
        stopped before every stage was done (Ctrl-C); run again with ``--resume``.
    workers : int
        workers of the cluster.
    wall_s : float
        wall time [s].
    out : str
        the folder.
    assumptions : dict
        what the figures rest on.
    store_problems : tuple of str
        store files not used (naming the file and why).
    """

    objectives: tuple
    constraints: dict
    n_evaluations: int
    n_ok: int
    n_failed: int
    n_feasible: int
    front: tuple
    best_infeasible: FrontPoint | None
    candidates: tuple
    recommended: CandidateCheck | None
    recommendation: str
    mu_ladder: tuple
    smallest_mu_met: int | None
    smallest_mu_met_nominal: int | None
    sensitivity: tuple
    computed_now: int
    skipped_stored: int
    interrupted: bool
    workers: int
    wall_s: float
    out: str
    assumptions: dict
    store_problems: tuple = field(default=())


def ranking_key(p: FrontPoint) -> tuple:
    """The recommendation's order: no mirror first, then the smallest ``mu``, the least power, the
    largest RPE margin, the trial number.

    Parameters
    ----------
    p : FrontPoint
        a point.

    Returns
    -------
    tuple
        the sort key.
    """
    return (p.mirror, p.mu, round(p.power_W, 9), -p.rpe_margin, p.trial)


def _distinct(points: Sequence[FrontPoint]) -> list[FrontPoint]:
    """Each design once (the search may ask the same point twice): its first trial."""
    seen: set[tuple] = set()
    out = []
    for p in sorted(points, key=lambda q: q.trial):
        key = tuple(sorted(p.params.items()))
        if key not in seen:
            seen.add(key)
            out.append(p)
    return out


def candidate_order(feasible: Sequence[FrontPoint]) -> list[FrontPoint]:
    """The order the candidates are verified in: the best design (:func:`ranking_key`) of each (mirror,
    micro-step ratio) first, in that order, then the others; each distinct design once.

    One per micro-step ratio first, so that a ratio the time domain refuses does not take every
    verification: the next ratio's best design is verified next.

    Parameters
    ----------
    feasible : sequence of FrontPoint
        the feasible evaluations.

    Returns
    -------
    list of FrontPoint
        the distinct designs in verification order.
    """
    distinct: list[FrontPoint] = []
    seen: set[tuple] = set()
    for p in sorted(feasible, key=ranking_key):
        key = tuple(sorted(p.params.items()))
        if key not in seen:
            seen.add(key)
            distinct.append(p)
    heads: list[FrontPoint] = []
    groups: set[tuple[int, int]] = set()
    for p in distinct:
        if (p.mirror, p.mu) not in groups:
            groups.add((p.mirror, p.mu))
            heads.append(p)
    return heads + [p for p in distinct if p not in heads]


def pareto_front(points: Sequence[FrontPoint]) -> tuple[FrontPoint, ...]:
    """The non-dominated points on (power, minus the RPE margin, ``log2(mu)``, mirror), by power.

    Parameters
    ----------
    points : sequence of FrontPoint
        the candidates (the feasible evaluations).

    Returns
    -------
    tuple of FrontPoint
        those no other point is at least as good as on every objective and better on one.
    """
    def obj(p: FrontPoint) -> tuple[float, ...]:
        return (p.power_W, -p.rpe_margin, math.log2(p.mu), float(p.mirror))

    objs = [obj(p) for p in points]
    out = []
    for i, p in enumerate(points):
        dominated = any(all(b <= a for a, b in zip(objs[i], objs[j])) and any(b < a for a, b in zip(objs[i], objs[j]))
                        for j in range(len(points)) if j != i)
        if not dominated:
            out.append(p)
    return tuple(sorted(out, key=lambda p: (p.power_W, p.trial)))


def _digest(data: Any) -> str:
    from mbs_io import dumps

    return "sha256:" + hashlib.sha256(dumps(data).encode("utf-8")).hexdigest()


def _run_stored(task, items: Mapping[int, Any], folder: Path, definition: dict, *, address, workers: int,
                threads: bool, stop: Callable[[], bool] | None = None):
    """Evaluate the ``items`` missing from the store in ``folder``; (records by index, computed, interrupted,
    workers, problems)."""
    from mbs_jitter.campaign.engine import record_of
    from mbs_jitter.campaign.store import CampaignStore
    from mbs_jitter.parallel import run_parallel

    store = CampaignStore(folder, definition, n_samples=max(1, len(items)))
    todo = {k: v for k, v in items.items() if k not in store.done()}
    computed = 0
    interrupted = False
    n_workers = 0
    if todo:
        def write(outcome) -> None:
            nonlocal computed
            rec = record_of(outcome)
            try:
                store.write(outcome.index, rec)
            except ValueError as exc:  # not storable (NaN): recorded as failed
                store.write(outcome.index, {"status": "failed", "task_wall_s": outcome.wall_s,
                                            "error": f"result not storable as JSON: {exc}"})
            computed += 1

        try:
            res = run_parallel(task, todo, workers=workers, scheduler=address, threads=threads, on_result=write,
                               key_prefix="design-run")
        finally:
            store.flush()
        interrupted = res.interrupted
        n_workers = res.workers
    return ({r["index"]: r for r in store.records()}, computed, len(items) - len(todo), interrupted, n_workers,
            list(store.problems))


def _assumptions(cfg: DesignConfig, samples, duration_s: float, settle_s: float) -> dict[str, str]:
    from mbs_jitter.design.drive import ECSS_CLAUSE, RESISTIVE_FACTOR, UNCERTAINTY_FACTORS

    n = len(samples) - 1
    return {
        "library": "optuna's NSGAIISampler (seeded, mixed categorical and continuous variables, constraints by "
                   "Trial.set_constraint), ask and tell by generation; resumed by replaying the seeded search "
                   "against the stored evaluations",
        "screen": "the drive's command lines (micro-step staircase harmonics, detent line) through the linear "
                  "model with the gearbox springs closed, weighted by the exact 'all'-convention RPE of a "
                  "sinusoid and summed (mbs_jitter.budget.screen); with the mirror, each line times the mirror "
                  "loop's residual ratio; it ranks, the time domain verifies",
        "robustness": (f"the worst of the nominal case and {n} Latin-hypercube samples (seed {cfg.seed}) of the "
                       f"[uncertainty] box, worst axis" if n else "the nominal case (no [uncertainty] samples)"),
        "power": "copper loss n_wings R I_peak^2 (i_A^2 + i_B^2 = I_peak^2 at every micro-step) plus the "
                 "friction's mechanical power; checked against the kernel's electrical input",
        "torque_margin": (f"{ECSS_CLAUSE}: T_available / (2 x sum of factored resistive torques + 1.1 x inertia) - "
                          f"1 with factors {UNCERTAINTY_FACTORS} and {RESISTIVE_FACTOR:g} on the resistive sum; the "
                          "standard's text was not consulted, the factors are stated to be replaced; detent "
                          "counted as friction, no harness or adhesion torque in the model"),
        "requirement_met": (f"requirement >= (1 + margin) x figure on every axis; margins: RPE {cfg.rpe_margin:g}, "
                            f"APE {cfg.ape_margin:g}, torque {cfg.torque_margin:g}"),
        "recommendation": "the first time-domain-verified candidate in the order: no mirror, smallest micro-step "
                          "ratio, least power, largest RPE margin; a design the screen passes and the time domain "
                          "fails is never recommended",
        "verification": (f"each candidate's written scenario: the nominal budget and a campaign of "
                         f"{cfg.verify_samples} [uncertainty] samples, {duration_s:g} s after {settle_s:g} s each "
                         f"(time-domain budget); lost steps: the output shaft's departure from the commanded "
                         f"ramp beyond one full step at the output"),
    }


def run_design(scenario, cfg: DesignConfig, text: str, out_dir: str | Path, *, workers: int = 2,
               scheduler: str | None = None, threads: bool = False, stop_after: int | None = None,
               on_evaluation: Callable[[int, dict], None] | None = None,
               on_stage: Callable[[str], None] | None = None) -> DesignRun:
    """Run or resume the co-design into ``out_dir`` (module docstring).

    Parameters
    ----------
    scenario : Scenario
        the validated scenario.
    cfg : DesignConfig
        the design table (checked: :func:`mbs_jitter.config.design.check_space`).
    text : str
        the scenario file's text (the candidates' files are written from it).
    out_dir : str or Path
        the design folder (claimed by the caller).
    workers : int, optional
        worker processes of the local cluster.
    scheduler : str or None, optional
        an existing Dask scheduler's address.
    threads : bool, optional
        local workers as threads of this process.
    stop_after : int or None, optional
        stop the search after this many evaluations computed (tests of resume).
    on_evaluation : Callable[[int, dict], None] or None, optional
        called after each evaluation of the search is stored.
    on_stage : Callable[[str], None] or None, optional
        called with the name of each stage as it starts.

    Returns
    -------
    DesignRun
        the front, the candidates, the recommendation, the ladder and the sensitivity.
    """
    from mbs_jitter.campaign.study import requirements_of, run_campaign
    from mbs_jitter.campaign.tables import select_table
    from mbs_jitter.design.screen import DesignTask, mirror_of, uncertainty_samples
    from mbs_jitter.design.search import OBJECTIVES, _cluster, run_search
    from mbs_jitter.design.verify import NominalTask, candidate_text, check_candidate, verification_window
    from mbs_jitter.scenario import load_scenario

    t0 = time.perf_counter()
    out = Path(out_dir)
    stage = on_stage or (lambda name: None)
    samples = uncertainty_samples(scenario, cfg.uncertainty_samples, cfg.seed)
    duration_s, settle_s = verification_window(scenario, cfg)
    _, _, budget = scenario.tables()
    req = requirements_of(scenario)
    constraints = {"rpe": f"RPE requirement >= (1 + {cfg.rpe_margin:g}) x robust screen RPE",
                   "ape": f"APE requirement >= (1 + {cfg.ape_margin:g}) x robust screen APE",
                   "torque": f"ECSS torque margin of safety >= {cfg.torque_margin:g}"}
    computed = skipped = 0
    problems: list[str] = []
    n_workers = 0
    candidates: list[CandidateCheck] = []
    ladder: list[LadderStep] = []
    sens: list[Sensitivity] = []
    interrupted = False
    with _cluster(workers, scheduler, threads) as address:
        stage("search")
        sr = run_search(scenario, cfg, samples, out / "search", workers=workers, scheduler=address, threads=threads,
                        stop_after=stop_after, on_evaluation=on_evaluation)
        computed, skipped, interrupted = sr.computed_now, sr.skipped_stored, sr.interrupted
        problems += sr.problems
        n_workers = sr.workers
        ok = [FrontPoint.of(r) for r in sr.records if r["status"] == "ok"]
        feasible = [p for p in ok if p.feasible]
        front = pareto_front(_distinct(feasible))
        best_inf = None
        if not feasible and ok:
            best_inf = min(ok, key=lambda p: (max(p.violation.values()), p.trial))
        chosen = candidate_order(feasible)[:cfg.verify]
        recs = {int(r["index"]): r for r in sr.records}
        if not interrupted and chosen:
            stage("verify")
            files, scens, mirrors = [], [], []
            (out / "candidates").mkdir(parents=True, exist_ok=True)
            from mbs_io import write_text

            for k, p in enumerate(chosen):
                m = mirror_of(p.params, budget)
                path = out / "candidates" / f"candidate_{k}.toml"
                write_text(path, candidate_text(text, p.params, scenario, cfg, m))
                sc_k = load_scenario(path)
                files.append(str(path))
                scens.append(sc_k)
                mirrors.append(select_table(sc_k).config if m is not None else None)
            defn = {"kind": "mbs-jitter design verification", "digest": _digest(
                {"candidates": [s.model_dump(mode="json", exclude={"design"}) for s in scens],
                 "window": [duration_s, settle_s]})}
            nominal, c, s_, intr, w, pr = _run_stored(NominalTask(tuple(scens), tuple(mirrors), duration_s, settle_s),
                                                     {k: k for k in range(len(scens))}, out / "verify" / "nominal",
                                                     defn, address=address, workers=workers, threads=threads)
            computed, skipped, n_workers = computed + c, skipped + s_, max(n_workers, w)
            problems += pr
            interrupted = interrupted or intr
            camp_records: list[list[dict]] = [[] for _ in scens]
            if cfg.verify_samples > 0 and not interrupted:
                for k, sc_k in enumerate(scens):
                    table = select_table(sc_k).config
                    run = run_campaign(sc_k, table, out / "verify" / f"candidate_{k}", scheduler=address,
                                       workers=workers, threads=threads)
                    computed, skipped = computed + run.computed_now, skipped + run.skipped_stored
                    n_workers = max(n_workers, run.workers)
                    problems += run.store_problems
                    if run.interrupted:
                        interrupted = True
                        break
                    from mbs_jitter.campaign.study import campaign_records

                    # as the campaign's statistics read them: a re-run sample's switched figures in place
                    camp_records[k] = campaign_records(sc_k, table, out / "verify" / f"candidate_{k}",
                                                       run.switched_rerun)
            if not interrupted:
                for k, p in enumerate(chosen):
                    nom = nominal.get(k)
                    candidates.append(check_candidate(p.trial, recs[p.trial], files[k], nom, camp_records[k], cfg,
                                                      req))
        if not interrupted:
            stage("ladder and sensitivity")
            extra_items, labels = _extra_items(scenario, cfg, candidates, front, best_inf)
            defn = {"kind": "mbs-jitter design extra", "digest": _digest(
                {"items": extra_items, "samples": list(samples), "design": cfg.model_dump(mode="json"),
                 "scenario": scenario.model_dump(mode="json", exclude={"design", "campaign"})})}
            extra, c, s_, intr, w, pr = _run_stored(DesignTask(scenario, cfg, tuple(samples)), extra_items,
                                                   out / "extra", defn, address=address, workers=workers,
                                                   threads=threads)
            computed, skipped, n_workers = computed + c, skipped + s_, max(n_workers, w)
            problems += pr
            interrupted = interrupted or intr
            if not interrupted:
                ladder, sens = _ladder_and_sensitivity(extra, labels, cfg, req)
    passed = [c for c in candidates if c.passed]
    recommended = passed[0] if passed else None
    if recommended is not None:
        rc = recommended
        why = (f"trial {rc.trial}: the first candidate (no mirror first, smallest micro-step ratio, least power) that "
               f"the time domain passes: RPE {(rc.time_rpe_rad or 0.0) * 1e9:.4g} nrad (margin "
               f"{rc.time_rpe_margin or 0.0:+.3f}), screen {rc.screen_rpe_rad * 1e9:.4g} nrad")
        skipped_c = [c for c in candidates[:candidates.index(rc)]]
        if skipped_c:
            why += "; before it, failed in the time domain: " + "; ".join(f"trial {c.trial} ({c.why})"
                                                                          for c in skipped_c)
    elif interrupted:
        why = "interrupted before the verification: run again with --resume"
    elif not feasible:
        why = ("no design of the space meets the requirements on the screen" +
               (f"; the best, trial {best_inf.trial}, misses by {max(best_inf.violation.values()):.3g} "
                f"(violations {best_inf.violation})" if best_inf is not None else ""))
    elif not candidates:
        why = "no candidate verified (verify = 0)"
    else:
        why = "every candidate the screen passed failed in the time domain: " + "; ".join(
            f"trial {c.trial} ({c.why})" for c in candidates)
    met = [s_.mu for s_ in ladder if s_.met]
    met_nom = [s_.mu for s_ in ladder if s_.nominal_met]
    return DesignRun(tuple(OBJECTIVES), constraints, len(sr.records), len(ok), len(sr.records) - len(ok),
                     len(feasible), front, best_inf, tuple(candidates), recommended, why, tuple(ladder),
                     min(met) if met else None, min(met_nom) if met_nom else None, tuple(sens), computed, skipped,
                     interrupted, n_workers, time.perf_counter() - t0, str(out),
                     _assumptions(cfg, samples, duration_s, settle_s), tuple(problems))


def _centre(cfg: DesignConfig, candidates, front, best_inf) -> dict[str, float] | None:
    for c in candidates:
        if c.passed:
            return dict(c.params)
    if front:
        return dict(sorted(front, key=ranking_key)[0].params)
    return dict(best_inf.params) if best_inf is not None else None


def _values_of(spec) -> list[float]:
    if spec.values is not None:
        return sorted(float(v) for v in spec.values)
    lo, hi = float(spec.low), float(spec.high)
    mid = math.sqrt(lo * hi) if spec.log else 0.5 * (lo + hi)
    return [lo, mid, hi]


def _extra_items(scenario, cfg: DesignConfig, candidates, front, best_inf):
    """The ladder's and the sensitivity's evaluations: index -> params, and index -> label."""
    from mbs_jitter.config.design import DEFAULT_VARIABLES

    items: dict[int, dict[str, float]] = {}
    labels: dict[int, tuple] = {}
    mus = tuple(cfg.variables["mu"].values or ()) if "mu" in cfg.variables else DEFAULT_VARIABLES["mu"]["values"]
    for mu in sorted(float(m) for m in mus):
        k = len(items)
        items[k] = {"mu": mu, "n_red": LADDER_N_RED}
        labels[k] = ("ladder", int(mu))
    centre = _centre(cfg, candidates, front, best_inf)
    if centre is not None:
        for name in sorted(cfg.variables):
            for v in _values_of(cfg.variables[name]):
                k = len(items)
                items[k] = {**centre, name: float(v)}
                labels[k] = ("sensitivity", name, float(v))
    return items, labels


def _ladder_and_sensitivity(extra: Mapping[int, dict], labels: Mapping[int, tuple], cfg: DesignConfig, req):
    ladder = []
    sens: dict[str, list[tuple[float, float | None, float | None]]] = {}
    for k in sorted(labels):
        rec = extra.get(k)
        ok = rec is not None and rec.get("status") == "ok"
        lab = labels[k]
        if lab[0] == "ladder":
            if ok:
                assert rec is not None
                ladder.append(LadderStep(int(lab[1]), float(rec["rpe_rad"]), float(rec["nominal_rpe_rad"]),
                                         float(rec["rpe_margin"]), float(rec["rpe_margin"]) >= cfg.rpe_margin,
                                         req.rpe_rad >= (1.0 + cfg.rpe_margin) * float(rec["nominal_rpe_rad"])))
        else:
            sens.setdefault(lab[1], []).append((lab[2], float(rec["rpe_margin"]) if ok and rec else None,
                                                float(rec["power_W"]) if ok and rec else None))
    out = []
    for name, rows in sens.items():
        margins = [m for _, m, _ in rows if m is not None]
        spread = (max(margins) - min(margins)) if margins else 0.0
        out.append(Sensitivity(name, tuple(v for v, _, _ in rows), tuple(m for _, m, _ in rows),
                               tuple(p for _, _, p in rows), float(spread)))
    return ladder, sorted(out, key=lambda s: (-s.spread, s.variable))
