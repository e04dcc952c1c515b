"""The project's one engine for parallel work: pure tasks on Dask, results to the caller as they finish.

:func:`run_parallel` calls ``fn(item)`` for every item, on a local cluster started for the call
(worker processes by default, one thread each; ``threads=True`` for threads of this process) or
on an existing cluster given by its scheduler address, and hands each outcome to a callback in
the parent process as soon as it finishes; the caller writes its files from there, so only one
process ever writes.

- A local cluster listens on 127.0.0.1 only, on ports chosen by the system, and opens no HTTP
  port at all: no dashboard, no status pages of the scheduler or the workers (Dask starts them
  even with ``dashboard_address=None``; the server classes here skip them). With threads it uses
  Dask's in-process transport: no socket.
- ``fn`` and the items must be picklable (worker processes, remote clusters). ``fn`` is pickled
  once in this process (cloudpickle; a scenario bound into it is a few kB) and those bytes travel
  with every task; each worker process unpickles them once (kept by their SHA-256), so what a
  task object caches for itself (a campaign's plan) is computed once per worker. The tasks have
  no dependency, so the scheduler spreads them over every worker. (An earlier version sent
  ``fn`` as one task the others depended on: the scheduler then placed every task on the worker
  holding it, and a 2-worker sweep ran on one worker: ``make demo`` 302 s.)
- A task whose function raises is recorded as failed with its error and the others go on; a task
  lost with its worker is run again on another worker by the scheduler (Dask's
  ``allowed-failures``); a task lost beyond that is recorded as failed, ``lost``.
- Ctrl-C (or the callback raising ``KeyboardInterrupt``) cancels what is pending, closes the
  cluster quietly (the workers ignore SIGINT, Dask's logging is silenced, a second Ctrl-C during
  the clean-up is ignored) and returns what finished, with ``interrupted`` set.
- Worker processes that fail to start (``Nanny failed to start worker process``) are retried
  once with a fresh cluster, then :class:`ParallelError` says so in one sentence.

Imports only the standard library, dask, distributed and cloudpickle (Dask's; imported when a call starts).
"""

from __future__ import annotations

import dataclasses
import functools
import logging
import signal
import sys
import threading
import time
import traceback
from contextlib import contextmanager
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, Callable, Iterator, Mapping, Sequence

__all__ = ["run_parallel", "safe_call", "ParallelResult", "TaskOutcome", "ParallelError", "local_cluster"]

_QUIET_LOGGERS = ("distributed", "tornado", "asyncio", "bokeh")


class ParallelError(RuntimeError):
    """The cluster could not be started or reached: says which and what to try."""


@dataclass(frozen=True)
class TaskOutcome:
    """What one task gave.

    Attributes
    ----------
    index : int
        the item's index (its position in a sequence, its key in a mapping).
    ok : bool
        the function returned.
    value : object
        what it returned (None when failed).
    error : str or None
        ``"<ExceptionType>: <message>"`` when failed.
    traceback : str or None
        the last frames of the error (None when ok or lost).
    lost : bool
        the task could not run at all (its workers lost beyond the retries, or it could not
        be sent to or read back from a worker).
    wall_s : float
        the function's own wall time [s] on its worker (0 when lost).
    """

    index: int
    ok: bool
    value: Any = None
    error: str | None = None
    traceback: str | None = None
    lost: bool = False
    wall_s: float = 0.0


@dataclass(frozen=True)
class ParallelResult:
    """What one :func:`run_parallel` call did.

    Attributes
    ----------
    results : mapping[int, object]
        index -> value of the tasks that returned, in completion order.
    failed : mapping[int, TaskOutcome]
        index -> :class:`TaskOutcome` of the tasks that raised or were lost, in completion order.
    order : tuple of int
        every finished index in completion order.
    interrupted : bool
        stopped early (Ctrl-C, the callback's ``KeyboardInterrupt``, ``stop_after``).
    wall_s : float
        wall time of the call [s], the cluster's start and stop included.
    workers : int
        workers the cluster had when the tasks were submitted (0 when there was nothing to do).
    """

    results: Mapping[int, Any]
    failed: Mapping[int, TaskOutcome]
    order: tuple[int, ...]
    interrupted: bool
    wall_s: float
    workers: int

    @property
    def n_finished(self) -> int:
        """Tasks finished (returned or failed)."""
        return len(self.order)


def safe_call(fn: Callable[[Any], Any], item: Any, index: int = -1) -> TaskOutcome:
    """``fn(item)`` as a :class:`TaskOutcome`: ok with the value, or failed with the error (never raises
    an ``Exception``; ``KeyboardInterrupt`` and ``SystemExit`` pass).

    Parameters
    ----------
    fn : callable
        the function of one item.
    item : object
        its argument.
    index : int, optional
        the item's index, kept in the outcome.

    Returns
    -------
    TaskOutcome
        ok with the value, or failed with the error's type, message and traceback.
    """
    t0 = time.perf_counter()
    try:
        value = fn(item)
    except Exception as exc:  # a failing task is data, not the end of the run
        return TaskOutcome(index, False, error=f"{type(exc).__name__}: {exc}",
                           traceback=traceback.format_exc(limit=5), wall_s=time.perf_counter() - t0)
    return TaskOutcome(index, True, value=value, wall_s=time.perf_counter() - t0)


#: the task functions unpickled in this process, by the SHA-256 of their pickle (a worker keeps the
#: functions of the calls it served; bounded: the oldest is dropped past ``_FUNCTIONS_MAX``)
_FUNCTIONS: dict[str, Any] = {}
_FUNCTIONS_MAX = 16


def _function(digest: str, payload: bytes) -> Callable[[Any], Any]:
    """The task function of ``payload`` (its cloudpickle), unpickled once per process."""
    fn = _FUNCTIONS.get(digest)
    if fn is None:
        import pickle

        fn = pickle.loads(payload)
        if len(_FUNCTIONS) >= _FUNCTIONS_MAX:
            _FUNCTIONS.pop(next(iter(_FUNCTIONS)))
        _FUNCTIONS[digest] = fn
    return fn


def _pickled_call(digest: str, payload: bytes, item: Any, index: int) -> TaskOutcome:
    """:func:`safe_call` of the function pickled in ``payload`` (a task of a worker process).

    The function's unpickling is timed with the task (it happens on a worker's first task); an
    error in it is the task's error, as an error of the function would be.
    """
    t0 = time.perf_counter()
    try:
        fn = _function(digest, payload)
    except Exception as exc:
        return TaskOutcome(index, False, error=f"{type(exc).__name__}: {exc}",
                           traceback=traceback.format_exc(limit=5), wall_s=time.perf_counter() - t0)
    outcome = safe_call(fn, item, index)
    return dataclasses.replace(outcome, wall_s=time.perf_counter() - t0)


def _worker_environment() -> dict[str, str]:
    """Environment of local worker processes: one thread for BLAS/OpenMP and numba (each worker is
    one thread on its own core; more would oversubscribe the cores the other workers use)."""
    return {k: "1" for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                             "VECLIB_MAXIMUM_THREADS", "NUMEXPR_NUM_THREADS", "NUMBA_NUM_THREADS")}


@functools.lru_cache(maxsize=None)
def _no_http_server_classes():
    """Scheduler and worker classes that do not start Dask's HTTP server (dashboard, status pages)."""
    from distributed import Scheduler, Worker
    from distributed.http.routing import RoutingApplication

    class NoHttpScheduler(Scheduler):
        def start_http_server(self, routes, dashboard_address, default_port=0, ssl_options=None):
            self.http_application = RoutingApplication([])
            self.http_server = None

    class NoHttpWorker(Worker):
        def start_http_server(self, routes, dashboard_address, default_port=0, ssl_options=None):
            self.http_application = RoutingApplication([])
            self.http_server = None

    return NoHttpScheduler, NoHttpWorker


@functools.lru_cache(maxsize=None)
def _process_worker_class():
    """The worker class of worker processes: no HTTP server, and SIGINT ignored (Ctrl-C reaches the
    whole process group; the parent stops the workers, they print nothing)."""
    _, NoHttpWorker = _no_http_server_classes()

    class ProcessWorker(NoHttpWorker):
        def __init__(self, *args, **kwargs):
            if threading.current_thread() is threading.main_thread():
                signal.signal(signal.SIGINT, signal.SIG_IGN)
            super().__init__(*args, **kwargs)

    # pickled by reference to the worker process: the module's ``ProcessWorker`` (its __getattr__)
    ProcessWorker.__module__, ProcessWorker.__qualname__ = __name__, "ProcessWorker"
    return ProcessWorker


def __getattr__(name: str) -> Any:
    # ``ProcessWorker``: the class the Nanny imports by name in each new worker process (built on
    # first use, so importing this module does not import distributed)
    if name == "ProcessWorker":
        return _process_worker_class()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def local_cluster(workers: int, *, threads: bool = False):
    """A local Dask cluster of ``workers`` one-thread workers with no HTTP port.

    Parameters
    ----------
    workers : int
        number of workers (>= 1).
    threads : bool, optional
        workers as threads of this process over the in-process transport (no socket);
        default: worker processes over TCP on 127.0.0.1, ports chosen by the system.

    Returns
    -------
    distributed.SpecCluster
        the cluster, to be closed by the caller (a context manager).
    """
    from distributed import Nanny, SpecCluster

    NoHttpScheduler, NoHttpWorker = _no_http_server_classes()
    if threads:
        protocol, host = "inproc://", None
        worker = {"cls": NoHttpWorker, "options": {"nthreads": 1, "protocol": protocol, "host": host,
                                                   "dashboard": False, "memory_limit": 0}}
    else:
        protocol, host = "tcp://", "127.0.0.1"
        worker = {"cls": Nanny, "options": {"nthreads": 1, "protocol": protocol, "host": host, "dashboard": False,
                                            "worker_class": _process_worker_class(), "env": _worker_environment(),
                                            "memory_limit": 1.0 / workers, "silence_logs": logging.CRITICAL}}
    scheduler = {"cls": NoHttpScheduler, "options": {"host": host, "port": 0, "protocol": protocol,
                                                     "dashboard": False, "dashboard_address": None}}
    return SpecCluster(scheduler=scheduler, workers={i: worker for i in range(workers)}, worker=worker,
                       silence_logs=logging.CRITICAL)


@contextmanager
def _quiet_dask() -> Iterator[None]:
    """Dask's, tornado's and asyncio's loggers silenced for the block, restored after."""
    names = [n for n in list(logging.root.manager.loggerDict)
             if n.split(".", 1)[0] in _QUIET_LOGGERS] + list(_QUIET_LOGGERS)
    saved = {n: logging.getLogger(n).level for n in names}
    for n in names:
        logging.getLogger(n).setLevel(logging.CRITICAL + 1)
    try:
        yield
    finally:
        for n, level in saved.items():
            logging.getLogger(n).setLevel(level)


@contextmanager
def _sigint_ignored() -> Iterator[None]:
    """SIGINT ignored for the block (in the main thread; elsewhere nothing changes)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


@contextmanager
def _sigint_deferred() -> Iterator[None]:
    """SIGINT held back for the block and raised as KeyboardInterrupt at its end (main thread only).

    Starting a cluster and its client is not interruptible cleanly: a KeyboardInterrupt inside
    Dask's start-up leaves a scheduler without workers (every task then fails) or a client whose
    finaliser waits a minute at exit. Holding the Ctrl-C until both exist lets the caller close
    them as after any other interruption.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []
    previous = signal.signal(signal.SIGINT, lambda signum, frame: caught.append(signum))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
    if caught:
        raise KeyboardInterrupt


def _quiet_client_finaliser() -> None:
    """Drop the one error Dask's ``Client.__del__`` prints at exit after an interrupted run.

    A client whose close timed out during an interruption tries again in its finaliser, at
    interpreter exit, when its event loop is gone, and Python prints that TimeoutError as a
    traceback. The process hook is wrapped once; every other unraisable error still reaches the
    previous hook.
    """
    previous = sys.unraisablehook
    if getattr(previous, "_drops_dask_client_finaliser", False):
        return

    def hook(unraisable) -> None:
        where = getattr(unraisable.object, "__qualname__", "")
        if where == "Client.__del__" and isinstance(unraisable.exc_value, (TimeoutError, OSError, RuntimeError)):
            return
        previous(unraisable)

    setattr(hook, "_drops_dask_client_finaliser", True)   # a mark on the function: installed once
    sys.unraisablehook = hook


def _start_local(workers: int, threads: bool, attempts: int = 2):
    last: BaseException | None = None
    for _ in range(attempts):
        try:
            return local_cluster(workers, threads=threads)
        except (RuntimeError, OSError, TimeoutError) as exc:  # e.g. "Nanny failed to start worker process"
            last = exc
    kind = "threads" if threads else "worker processes"
    hint = "" if threads else " (try fewer --workers, or --threads)"
    raise ParallelError(f"the local Dask cluster of {workers} {kind} did not start after {attempts} attempts: "
                        f"{type(last).__name__}: {last}{hint}") from None


def _connect(scheduler: str, timeout_s: float):
    from distributed import Client

    try:
        return Client(scheduler, set_as_default=False, timeout=timeout_s)
    except (OSError, TimeoutError, ValueError) as exc:
        raise ParallelError(f"cannot reach the Dask scheduler at {scheduler!r} within {timeout_s:g} s: "
                            f"{type(exc).__name__}: {exc}") from None


def run_parallel(
    fn: Callable[[Any], Any],
    items: Sequence[Any] | Mapping[int, Any],
    *,
    workers: int = 2,
    scheduler: str | None = None,
    threads: bool = False,
    on_result: Callable[[TaskOutcome], None] | None = None,
    retries: int = 2,
    stop_after: int | None = None,
    key_prefix: str = "task",
    connect_timeout_s: float = 30.0,
    preflight: Callable[[], str | None] | None = None,
) -> ParallelResult:
    """Call ``fn(item)`` for every item on Dask; hand each outcome to ``on_result`` as it finishes.

    Parameters
    ----------
    fn : callable
        pure function of one item (picklable with its bound data unless ``threads``).
    items : sequence[object] or mapping[int, object]
        the items: a sequence (index = position) or a mapping index -> item.
    workers : int, optional
        workers of the local cluster (ignored with ``scheduler``).
    scheduler : str or None, optional
        address of an existing cluster's scheduler (e.g. ``tcp://10.0.0.5:8786``); None
        starts a local cluster for this call and closes it at the end.
    threads : bool, optional
        local workers as threads of this process (default: processes; numerical code that
        holds the GIL gains nothing from threads).
    on_result : callable or None, optional
        called in this process with each :class:`TaskOutcome`, in completion order; it
        may raise ``KeyboardInterrupt`` to stop (as Ctrl-C does).
    retries : int, optional
        resubmissions of a task whose error escaped :func:`safe_call` (e.g. it could not
        be unpickled on the worker); lost workers are the scheduler's ``allowed-failures``.
    stop_after : int or None, optional
        stop (as on Ctrl-C) once this many tasks have finished (tests of resuming).
    key_prefix : str, optional
        prefix of the Dask task keys (``<prefix>-<index>``), seen on a shared cluster.
    connect_timeout_s : float, optional
        how long to wait for an existing scheduler [s].
    preflight : callable or None, optional
        run once on every worker before any task (``Client.run``); it returns None when
        the node can run the tasks, else one sentence naming what the node lacks. A message, or a
        preflight that cannot even be loaded on a worker (the project not installed there), stops
        the call with :class:`ParallelError` naming the worker (workers that join later are not
        checked).

    Returns
    -------
    ParallelResult
        the values and failures of the tasks, and how the call ended.

    Raises
    ------
    ValueError
        ``workers`` below 1.
    ParallelError
        The local cluster did not start (after one retry), the scheduler cannot be reached, or a
        worker fails the ``preflight`` check.
    """
    import distributed  # noqa: F401  (configures its loggers on import: before they are silenced)

    t0 = time.perf_counter()
    if isinstance(items, Mapping):
        todo = [(int(k), v) for k, v in items.items()]
    else:
        todo = list(enumerate(items))
    results: dict[int, Any] = {}
    failed: dict[int, TaskOutcome] = {}
    order: list[int] = []

    def done(interrupted: bool, n_workers: int) -> ParallelResult:
        return ParallelResult(MappingProxyType(results), MappingProxyType(failed), tuple(order), interrupted,
                              time.perf_counter() - t0, n_workers)

    if not todo:
        return done(False, 0)
    if scheduler is None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise ValueError(f"workers = {workers!r}: must be a whole number >= 1")

    interrupted = False
    n_workers = 0
    with _quiet_dask():
        cluster = client = None
        futures: list = []
        _quiet_client_finaliser()
        try:
            with _sigint_deferred():  # a Ctrl-C while Dask starts would leave half-made objects behind
                if scheduler is None:
                    from distributed import Client

                    cluster = _start_local(workers, threads)
                    client = Client(cluster, set_as_default=False)
                else:
                    client = _connect(scheduler, connect_timeout_s)
            from distributed import as_completed

            n_workers = len(client.scheduler_info().get("workers", {}))
            if preflight is not None:
                _check_workers(client, preflight)
            # no task depends on another: the scheduler spreads them over the workers (a dependency
            # held by one worker drew every task to it)
            call: Callable[..., TaskOutcome]
            head: tuple[Any, ...]
            if threads and scheduler is None:  # in-process transport: nothing is pickled
                call, head = safe_call, (fn,)
            else:  # pickled once here, unpickled once per worker process
                import hashlib

                import cloudpickle

                payload = cloudpickle.dumps(fn)
                call, head = _pickled_call, (hashlib.sha256(payload).hexdigest(), payload)
            futures = [client.submit(call, *head, item, index, key=f"{key_prefix}-{index}-{time.time_ns()}",
                                     retries=retries, pure=False) for index, item in todo]
            index_of = {f.key: index for f, (index, _) in zip(futures, todo)}
            for fut in as_completed(futures, loop=client.loop):
                index = index_of[fut.key]
                try:
                    outcome = fut.result()
                except Exception as exc:  # the task could not run at all (workers lost beyond the retries, ...)
                    outcome = TaskOutcome(index, False, error=f"{type(exc).__name__}: {exc}", lost=True)
                if outcome.ok:
                    results[index] = outcome.value
                else:
                    failed[index] = outcome
                order.append(index)
                if on_result is not None:
                    on_result(outcome)
                if stop_after is not None and len(order) >= stop_after:
                    interrupted = True
                    break
        except KeyboardInterrupt:
            interrupted = True
        finally:
            with _sigint_ignored():
                _close(client, cluster, futures)
    return done(interrupted or len(order) < len(todo), n_workers)


def _check_workers(client, preflight: Callable[[], str | None]) -> None:
    """Run ``preflight`` on every worker; ParallelError naming the first worker that fails it."""
    try:
        answers = client.run(preflight, on_error="return")
    except Exception as exc:  # the check could not be sent at all
        raise ParallelError(f"the node check could not run on the workers: {type(exc).__name__}: {exc}") from None
    for worker, answer in sorted(answers.items()):
        if isinstance(answer, BaseException):
            hint = (" (is the project installed there, at the same version?)"
                    if isinstance(answer, (ImportError, AttributeError)) else "")
            raise ParallelError(f"worker {worker} cannot run the node check: {type(answer).__name__}: "
                                f"{answer}{hint}")
        if answer:
            raise ParallelError(f"worker {worker}: {answer}")


def _close(client, cluster, futures) -> None:
    """Cancel what is pending and close the client and the local cluster; errors of the shutdown are ignored."""
    for step in (lambda: client.cancel(futures) if futures else None,
                 lambda: client.close(timeout=5) if client is not None else None,
                 lambda: cluster.close(timeout=10) if cluster is not None else None):
        try:
            step()
        except Exception:  # a cluster being torn down may raise anything; what finished is kept
            pass
