"""Run the samples of a campaign on the project's parallel engine and store each one as it finishes.

The work is :func:`mbs_jitter.parallel.run_parallel` (a local cluster of worker processes on
127.0.0.1 with no HTTP port, or an existing cluster; failures recorded; lost workers' tasks run
again; quiet Ctrl-C). This module turns its outcomes into the store's records, written by the
parent process only, as they arrive: ``status`` ``ok`` with the task's values, or ``failed`` with
the error (``lost`` when the task could not run at all), and ``task_wall_s``. A task's value that
JSON cannot hold (NaN, infinity: a diverged simulation) is stored as a failed sample saying so.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Callable, Mapping, Sequence

from mbs_jitter.campaign.store import CampaignStore, StoreError
from mbs_jitter.parallel import TaskOutcome, run_parallel

__all__ = ["run_tasks", "record_of", "EngineResult"]


def record_of(outcome: TaskOutcome) -> dict:
    """The store record of one task's outcome.

    Parameters
    ----------
    outcome : TaskOutcome
        the outcome of one sample's task (:func:`mbs_jitter.parallel.run_parallel`).

    Returns
    -------
    dict
        ``status`` (``ok`` or ``failed``), the task's values or its error (with its traceback, or
        ``lost``), and ``task_wall_s``.
    """
    if outcome.ok:
        rec = {"status": "ok", **dict(outcome.value)}
    elif outcome.lost:
        rec = {"status": "failed", "error": outcome.error, "lost": True}
    else:
        rec = {"status": "failed", "error": outcome.error, "traceback": outcome.traceback}
    rec["task_wall_s"] = outcome.wall_s
    return rec


@dataclass(frozen=True)
class EngineResult:
    """What one run did: samples computed now, skipped (already stored), interrupted, wall time [s], workers.

    Attributes
    ----------
    computed : tuple[int, ...]
        the samples computed in this run, in the order they were stored.
    skipped : int
        number of samples already stored.
    interrupted : bool
        the run stopped before all samples were computed (Ctrl-C, ``stop_after``).
    wall_s : float
        wall time of the run [s].
    workers : int
        number of workers the samples ran on (0 when nothing was left to compute).
    """

    computed: tuple[int, ...]
    skipped: int
    interrupted: bool
    wall_s: float
    workers: int


def run_tasks(
    task: Callable[[int], Mapping[str, Any]],
    n: int,
    store: CampaignStore,
    *,
    scheduler: str | None = None,
    workers: int = 2,
    threads: bool = False,
    retries: int = 2,
    on_done: Callable[[int, dict], None] | None = None,
    stop_after: int | None = None,
    indices: Sequence[int] | None = None,
    preflight: Callable[[], str | None] | None = None,
) -> EngineResult:
    """Compute the samples ``0 .. n - 1`` missing from ``store``.

    Parameters
    ----------
    task : Callable[[int], Mapping[str, Any]]
        pure function of the sample index returning a JSON-able mapping (picklable unless
        ``threads``; sent to the cluster once).
    n : int
        samples of the campaign.
    store : CampaignStore
        where each record is written as it arrives (then the index, at the end of the run).
    scheduler : str or None, optional
        address of an existing cluster's scheduler; None starts a local one.
    workers, threads : int and bool, optional
        the local cluster's workers and whether they are threads of this process.
    retries : int, optional
        resubmissions of a task that errs outside the task wrapper.
    on_done : Callable[[int, dict], None] or None, optional
        called in the parent with (index, record) after each sample is stored; it may raise
        ``KeyboardInterrupt`` to stop.
    stop_after : int or None, optional
        stop (as on Ctrl-C) after this many samples stored in this run (tests of resume).
    indices : sequence of int or None, optional
        only these samples (e.g. the time-domain check of a fast campaign); default all ``n``.
    preflight : Callable[[], str or None] or None, optional
        run once on every worker before the samples (see :func:`mbs_jitter.parallel.run_parallel`).

    Returns
    -------
    EngineResult
        what the run did.
    """
    t0 = time.perf_counter()
    if indices is None:
        todo = store.missing(n)
        skipped = n - len(todo)
    else:
        wanted = sorted({int(i) for i in indices})
        todo = [i for i in wanted if i not in store.done()]
        skipped = len(wanted) - len(todo)
    if not todo:
        return EngineResult((), skipped, False, time.perf_counter() - t0, 0)
    computed: list[int] = []

    def write(outcome: TaskOutcome) -> None:
        rec = record_of(outcome)
        try:
            store.write(outcome.index, rec)
        except StoreError:
            raise
        except ValueError as exc:  # e.g. NaN in the values: the sample is data, recorded as failed
            rec = {"status": "failed", "task_wall_s": outcome.wall_s,
                   "error": f"result not storable as JSON (a NaN or infinite value: diverged?): {exc}"}
            store.write(outcome.index, rec)
        computed.append(outcome.index)
        if on_done is not None:
            on_done(outcome.index, rec)

    try:
        res = run_parallel(task, {i: i for i in todo}, workers=workers, scheduler=scheduler, threads=threads,
                           on_result=write, retries=retries, stop_after=stop_after, key_prefix="campaign-sample",
                           preflight=preflight)
    finally:
        store.flush()
    return EngineResult(tuple(computed), skipped, res.interrupted, time.perf_counter() - t0, res.workers)
