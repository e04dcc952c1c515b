"""The multi-objective search of the drive's design: optuna's NSGA-II, generation by generation on Dask.

The library (why optuna, and not pymoo, is in the package README): a study of optuna's
:class:`optuna.samplers.NSGAIISampler` (seeded) with the space's sets as categorical distributions
and its ranges as float distributions (logarithmic where asked), the constraints given to each
trial (``Trial.set_constraint``: feasible when every value is <= 0), driven by ask and tell. No
optimiser is written here.

Objectives, all minimised: the drive's electrical power [W]; minus the robust RPE margin (the
front is "power against margin"); the driver's complexity ``log2(mu)``; the mirror (0 none, 1 a
mirror). Constraints: the RPE and APE margins and the torque margin at least those asked
(``violation`` of :func:`mbs_jitter.design.screen.evaluate_design`).

Each generation's ``population`` trials are asked, evaluated together on the project's parallel
engine (:func:`mbs_jitter.parallel.run_parallel`: one local cluster of worker processes kept for
the whole search, or ``--scheduler``), stored as they arrive (one file per evaluation, the
campaign's store :class:`~mbs_jitter.campaign.store.CampaignStore`, index = trial number) and told
in trial order, so the search is a pure function of (scenario, table): the same seed gives the same
trials and the same front whatever the workers or the order the evaluations finish in.

Resume. Optuna keeps no sampler state between processes (its RNG restarts from the seed: optuna
issue 3255), so a resumed search is replayed: the same seeded sampler asks the same trials again,
told the same stored values, and only the trials missing from the store are evaluated. A stored
evaluation whose parameters are not the ones the replay asks (another optuna version) stops the
search with a :class:`~mbs_jitter.campaign.store.StoreError` naming the trial. The store is keyed on
the scenario's content, the space, the seed, the margins and the robust screen's samples
(:func:`search_definition`).
"""

from __future__ import annotations

import contextlib
import hashlib
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterator, Mapping

from mbs_jitter.config.design import DesignConfig

__all__ = ["search_definition", "distributions", "objectives", "run_search", "SearchRun", "OBJECTIVES"]

#: the objectives, in the study's order, all minimised
OBJECTIVES = ("power_W", "minus_rpe_margin", "log2_mu", "mirror")


def distributions(cfg: DesignConfig) -> dict[str, Any]:
    """The space as optuna distributions: a set categorical, a range a float (logarithmic when asked).

    Parameters
    ----------
    cfg : DesignConfig
        the design table.

    Returns
    -------
    dict
        variable name -> ``optuna.distributions.BaseDistribution``, sorted by name.
    """
    from optuna.distributions import CategoricalDistribution, FloatDistribution

    out: dict[str, Any] = {}
    for name in sorted(cfg.variables):
        spec = cfg.variables[name]
        if spec.values is not None:
            out[name] = CategoricalDistribution(tuple(float(v) for v in spec.values))
        else:
            assert spec.low is not None and spec.high is not None
            out[name] = FloatDistribution(float(spec.low), float(spec.high), log=bool(spec.log))
    return out


def objectives(record: Mapping[str, Any]) -> list[float]:
    """The objectives of one stored evaluation (:data:`OBJECTIVES`).

    Parameters
    ----------
    record : Mapping[str, Any]
        an ``ok`` evaluation's record.

    Returns
    -------
    list of float
        power, minus the RPE margin, ``log2(mu)``, the mirror.
    """
    return [float(record["power_W"]), -float(record["rpe_margin"]), math.log2(int(record["mu"])),
            float(record["mirror"])]


def search_definition(scenario, cfg: DesignConfig, samples) -> dict:
    """What identifies a search in its store: the scenario's content (its ``[design]`` and
    ``[campaign]`` tables aside), the space, population, seed, margins and the screen's samples.

    Parameters
    ----------
    scenario : Scenario
        the validated scenario.
    cfg : DesignConfig
        the design table.
    samples : sequence of dict
        the uncertainty samples of the robust screen.

    Returns
    -------
    dict
        ``kind``, ``digest`` (SHA-256 of the above), ``design`` (the table) and ``scenario`` (its source).
    """
    from mbs_io import dumps

    table = cfg.model_dump(mode="json")
    searched = {k: table[k] for k in ("variables", "population", "seed", "uncertainty_samples", "rpe_margin",
                                      "ape_margin", "torque_margin")}
    data = {"scenario": scenario.model_dump(mode="json", exclude={"design", "campaign"}), "search": searched,
            "samples": list(samples), "objectives": list(OBJECTIVES)}
    digest = "sha256:" + hashlib.sha256(dumps(data).encode("utf-8")).hexdigest()
    return {"kind": "mbs-jitter design search", "scenario": scenario.source, "digest": digest, "design": searched}


@dataclass(frozen=True)
class SearchRun:
    """What one run of the search did, and every stored evaluation.

    Attributes
    ----------
    records : tuple of dict
        every evaluation of the search so far, by trial number (``ok`` or ``failed``).
    computed_now : int
        evaluations computed by this run.
    skipped_stored : int
        evaluations found in the store (not computed again).
    interrupted : bool
        the run stopped before the search's evaluations were done.
    workers : int
        workers the evaluations ran on (0 when nothing was computed).
    wall_s : float
        wall time of the run [s].
    problems : tuple of str
        store files not used (one line each, naming the file and why).
    """

    records: tuple
    computed_now: int
    skipped_stored: int
    interrupted: bool
    workers: int
    wall_s: float
    problems: tuple = ()


@contextlib.contextmanager
def _cluster(workers: int, scheduler: str | None, threads: bool) -> Iterator[str | None]:
    """The address the generations run on: ``scheduler``, or a local cluster of worker processes kept
    for the whole search (so each worker builds its spacecraft once); None for local threads."""
    if scheduler is not None or threads:
        yield scheduler
        return
    from mbs_jitter.parallel import ParallelError, local_cluster

    try:
        cluster = local_cluster(workers)
    except Exception as exc:  # the machine could not start the workers
        raise ParallelError(f"the local cluster of {workers} worker processes did not start: "
                            f"{type(exc).__name__}: {exc}") from None
    try:
        yield cluster.scheduler_address
    finally:
        with contextlib.suppress(Exception):
            cluster.close()


def run_search(scenario, cfg: DesignConfig, samples, out_dir: str | Path, *, workers: int = 2,
               scheduler: str | None = None, threads: bool = False, stop_after: int | None = None,
               on_evaluation: Callable[[int, dict], None] | None = None,
               task: Callable[[Mapping[str, float]], dict] | None = None) -> SearchRun:
    """Run or resume the search into ``out_dir`` (module docstring).

    Parameters
    ----------
    scenario : Scenario
        the validated scenario.
    cfg : DesignConfig
        the design table (space, evaluations, population, seed, margins).
    samples : sequence of dict
        the robust screen's uncertainty samples (:func:`mbs_jitter.design.screen.uncertainty_samples`).
    out_dir : str or Path
        the store's folder (a folder of another search is refused: ``StoreError``).
    workers : int, optional
        worker processes of the local cluster.
    scheduler : str or None, optional
        an existing Dask scheduler's address (None: a local cluster).
    threads : bool, optional
        local workers as threads of this process.
    stop_after : int or None, optional
        stop (as on Ctrl-C) after this many evaluations computed in this run (tests of resume).
    on_evaluation : Callable[[int, dict], None] or None, optional
        called in this process with (trial number, record) after each evaluation is stored.
    task : Callable or None, optional
        replaces the robust screen (:class:`~mbs_jitter.design.screen.DesignTask`), e.g. by a cheaper function.

    Returns
    -------
    SearchRun
        the stored evaluations and what this run did.

    Raises
    ------
    mbs_jitter.campaign.store.StoreError
        The folder holds another search, or a stored evaluation is not the replay's trial.
    mbs_jitter.parallel.ParallelError
        The cluster could not be started or reached.
    """
    import optuna
    from optuna.trial import TrialState

    from mbs_jitter.campaign.engine import record_of
    from mbs_jitter.campaign.store import CampaignStore, StoreError
    from mbs_jitter.design.screen import DesignTask
    from mbs_jitter.parallel import TaskOutcome, run_parallel

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    t0 = time.perf_counter()
    fn = task if task is not None else DesignTask(scenario, cfg, tuple(samples))
    store = CampaignStore(out_dir, search_definition(scenario, cfg, samples), n_samples=cfg.evaluations)
    sampler = optuna.samplers.NSGAIISampler(population_size=cfg.population, seed=cfg.seed)
    study = optuna.create_study(directions=["minimize"] * len(OBJECTIVES), sampler=sampler)
    dists = distributions(cfg)
    computed = skipped = 0
    interrupted = False
    n_workers = 0
    with _cluster(workers, scheduler, threads) as address:
        n = 0
        while n < cfg.evaluations and not interrupted:
            trials = [study.ask(dists) for _ in range(min(cfg.population, cfg.evaluations - n))]
            params = {t.number: {k: float(v) for k, v in t.params.items()} for t in trials}
            done = store.done()
            records = {r["index"]: r for r in store.records() if r["index"] in params}
            for k, rec in records.items():
                if rec.get("params") is not None and rec["params"] != params[k]:
                    raise StoreError(f"{store.sample_path(k)}: evaluation {k} holds {rec['params']}, the search "
                                     f"asks {params[k]} (another optuna version?): use another --out")
            todo = {k: p for k, p in params.items() if k not in done}
            skipped += len(params) - len(todo)

            def write(outcome: TaskOutcome) -> None:
                nonlocal computed
                rec = record_of(outcome)
                rec.setdefault("params", params[outcome.index])
                try:
                    store.write(outcome.index, rec)
                except StoreError:
                    raise
                except ValueError as exc:  # not storable (NaN): data, recorded as failed
                    rec = {"status": "failed", "params": params[outcome.index], "task_wall_s": outcome.wall_s,
                           "error": f"result not storable as JSON: {exc}"}
                    store.write(outcome.index, rec)
                computed += 1
                if on_evaluation is not None:
                    on_evaluation(outcome.index, rec)

            if todo:
                left = None if stop_after is None else stop_after - computed
                if left is not None and left <= 0:
                    interrupted = True
                    break
                try:
                    res = run_parallel(fn, todo, workers=workers, scheduler=address, threads=threads,
                                       on_result=write, stop_after=left, key_prefix="design-evaluation")
                finally:
                    store.flush()
                n_workers = max(n_workers, res.workers)
                if res.interrupted:
                    interrupted = True
                    break
            by_index = {r["index"]: r for r in store.records() if r["index"] in params}
            for t in trials:
                rec = by_index[t.number]
                if rec["status"] != "ok":
                    study.tell(t, state=TrialState.FAIL)
                    continue
                for key in ("rpe", "ape", "torque"):
                    t.set_constraint(key, float(rec["violation"][key]))
                study.tell(t, objectives(rec))
            n += len(trials)
    return SearchRun(tuple(store.records()), computed, skipped, interrupted, n_workers, time.perf_counter() - t0,
                     tuple(store.problems))
