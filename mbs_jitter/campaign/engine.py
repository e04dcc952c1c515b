"""Run the samples of a campaign on Dask and store each one as it finishes.

A :class:`distributed.LocalCluster` by default (worker processes over TCP bound to 127.0.0.1,
no dashboard; ``processes=False``: threads in this process over the in-process transport, no
socket, but the budget's numerical parts hold the GIL, so threads do not speed it up) or an existing cluster by its scheduler address. Each task is a pure function of
the sample index (the campaign and the scenario are bound into it); a task whose function
raises is recorded as ``failed`` with its error and the campaign goes on; a task lost with its
worker is run again on another worker by the scheduler (Dask's ``allowed-failures``, 3 by
default), and ``retries`` resubmits a task whose error escaped the task wrapper (e.g. it could
not be deserialised). Only the parent process writes the store.
"""

from __future__ import annotations

import time
import traceback
from dataclasses import dataclass
from typing import Any, Callable, Mapping

from mbs_jitter.campaign.store import CampaignStore

__all__ = ["run_tasks", "safe_call", "EngineResult"]


def safe_call(task: Callable[[int], Mapping[str, Any]], index: int) -> dict:
    """``task(index)`` as a record: ``status`` ``ok`` with its values, or ``failed`` with the error."""
    t0 = time.perf_counter()
    try:
        out = dict(task(index))
        rec = {"status": "ok", **out}
    except Exception as exc:  # a failing sample is data, not the end of the campaign
        rec = {"status": "failed", "error": f"{type(exc).__name__}: {exc}",
               "traceback": traceback.format_exc(limit=5)}
    rec["task_wall_s"] = time.perf_counter() - t0
    return rec


@dataclass(frozen=True)
class EngineResult:
    """What one run did: samples computed now, skipped (already stored), interrupted, wall time [s]."""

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
    address: str | None = None,
    n_workers: int = 2,
    processes: bool = True,
    retries: int = 2,
    on_done: Callable[[int, dict], None] | None = None,
    stop_after: int | None = None,
) -> EngineResult:
    """Compute the samples ``0 .. n - 1`` missing from ``store``.

    Parameters
    ----------
    task : pure function of the sample index returning a JSON-able mapping (picklable when the
        cluster uses processes or is remote).
    address : scheduler address of an existing cluster; None starts a local one.
    n_workers, processes : the local cluster's workers and whether they are processes.
    retries : resubmissions of a task that errs outside the wrapper (lost workers: the scheduler's
        ``allowed-failures``).
    on_done : called in the parent with (index, record) after each sample is stored.
    stop_after : stop (as on Ctrl-C) after this many samples stored in this run (tests of resume).
    """
    from distributed import Client, LocalCluster, as_completed

    t0 = time.perf_counter()
    todo = store.missing(n)
    skipped = n - len(todo)
    if not todo:
        return EngineResult((), skipped, False, time.perf_counter() - t0, 0)
    if n_workers < 1:
        raise ValueError(f"n_workers = {n_workers} must be >= 1")
    cluster = None
    if address is None:
        # threads talk in-process (no socket at all); processes over TCP bound to 127.0.0.1
        net = {"host": "127.0.0.1"} if processes else {}
        cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=processes,
                               dashboard_address=None, silence_logs=40, **net)
        client = Client(cluster, set_as_default=False)
    else:
        client = Client(address, set_as_default=False, timeout=30)
    computed: list[int] = []
    interrupted = False
    futures = []
    try:
        workers = len(client.scheduler_info().get("workers", {}))
        futures = [client.submit(safe_call, task, i, key=f"campaign-sample-{i}", retries=retries, pure=False)
                   for i in todo]
        index_of = {f.key: i for f, i in zip(futures, todo)}
        for fut in as_completed(futures, loop=client.loop):
            i = index_of[fut.key]
            try:
                rec = fut.result()
            except Exception as exc:  # the task could not run at all (e.g. workers lost beyond the retries)
                rec = {"status": "failed", "error": f"{type(exc).__name__}: {exc}", "lost": True}
            store.write(i, rec)
            computed.append(i)
            if on_done is not None:
                on_done(i, rec)
            if stop_after is not None and len(computed) >= stop_after:
                interrupted = True
                break
    except KeyboardInterrupt:
        interrupted = True
    finally:
        if futures:
            client.cancel(futures)
        client.close()
        if cluster is not None:
            cluster.close()
    return EngineResult(tuple(computed), skipped, interrupted, time.perf_counter() - t0, workers)
