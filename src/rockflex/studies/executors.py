"""Executors: the ways a study's tasks run — in this process, on local processes, on a Dask
cluster — each behind a :class:`concurrent.futures.Executor`, chosen by one factory,
:func:`get_executor`. Sweeps, fragility and the paper use the same ones.

A task is ``fn(shared, item)``: ``shared`` (the plan and the records, say) reaches every
worker once — inherited by forked processes or pickled once per process, scattered once to
every Dask worker — and each submitted task carries only a small handle to it."""
from __future__ import annotations

import abc
import concurrent.futures as cf
import multiprocessing
import os
import threading
import uuid
from contextlib import contextmanager
from dataclasses import dataclass

from ..errors import InputError

__all__ = ["EXECUTORS", "default_workers", "worker_count", "get_executor", "Backend", "Session",
           "SerialBackend", "ProcessBackend", "DaskBackend", "SerialExecutor", "InjectedFailure"]


def default_workers() -> int:
    """The cores this process may use (the default number of local processes)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:                  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def worker_count(workers) -> int:
    """``workers`` as a number of local processes (None: :func:`default_workers`)."""
    n = default_workers() if workers is None else int(workers)
    if n < 1:
        raise InputError("workers", f"must be at least 1, got {workers}")
    return n


# ---- a session: an open executor and the handle of the shared data ----------------------

@dataclass
class Session:
    """An open executor. Submit ``fn(handle, item)``: the task receives the shared data.

    executor : the :class:`concurrent.futures.Executor`;  handle : stands for the shared
    data in submitted calls;  workers : tasks that run at once;  max_pending : tasks
    submitted ahead of the results read (None: all at once)
    """

    executor: cf.Executor
    handle: object
    workers: int
    max_pending: int | None = None

    def results(self, fn, items, *, ordered: bool = False):
        """An iterator of ``(item, fn(shared, item))``, as the tasks complete (``ordered``:
        in the order of ``items``). With ``max_pending`` None every task is submitted now
        — pools start their processes here — else as earlier results are read."""
        items = list(items)
        if self.max_pending is None:
            futures = {self.executor.submit(fn, self.handle, item): item for item in items}
            return self._all(futures, ordered)
        return self._window(fn, items, ordered)

    @staticmethod
    def _all(futures: dict, ordered: bool):
        for fut in (futures if ordered else cf.as_completed(futures)):
            yield futures[fut], fut.result()

    def _window(self, fn, items: list, ordered: bool):
        pending, source = {}, iter(items)
        while True:
            for item in source:
                pending[self.executor.submit(fn, self.handle, item)] = item
                if len(pending) >= self.max_pending:
                    break
            if not pending:
                return
            if ordered:
                fut = next(iter(pending))                 # dicts keep the submission order
            else:
                fut = next(iter(cf.wait(pending, return_when=cf.FIRST_COMPLETED).done))
            item = pending.pop(fut)
            yield item, fut.result()


# ---- the backends ---------------------------------------------------------------------

class Backend(abc.ABC):
    """One way of running tasks (the common interface of the backends, as xarray's
    ``ChunkManagerEntrypoint``); ``name`` labels it in run information."""

    name = ""

    @abc.abstractmethod
    def open(self, shared, tasks: int):
        """A context manager: start the executor for ``tasks`` tasks that share ``shared``,
        yield a :class:`Session`, shut it down (cancelling what is left if the body raised)."""


class InjectedFailure(RuntimeError):
    """Raised by the tasks a failing :class:`SerialExecutor` refuses (a test hook)."""


class SerialExecutor(cf.Executor):
    """Runs each task in this process as it is submitted. ``fail_after``: run that many
    tasks, then fail every later one with :class:`InjectedFailure` (to test resuming)."""

    def __init__(self, fail_after: int | None = None):
        self.fail_after = fail_after
        self.ran = 0

    def submit(self, fn, /, *args, **kwargs):
        future = cf.Future()
        if self.fail_after is not None and self.ran >= self.fail_after:
            future.set_exception(InjectedFailure(f"injected failure after {self.fail_after} tasks"))
            return future
        try:
            result = fn(*args, **kwargs)
        except Exception as exc:
            future.set_exception(exc)
        else:
            future.set_result(result)
        self.ran += 1
        return future


class SerialBackend(Backend):
    """In this process, one task at a time, each result read before the next task runs."""

    name = "serial"

    def __init__(self, fail_after: int | None = None):
        self.fail_after = fail_after

    @contextmanager
    def open(self, shared, tasks: int):
        with SerialExecutor(self.fail_after) as executor:
            yield Session(executor, shared, 1, max_pending=1)


class ProcessBackend(Backend):
    """Local processes (:class:`concurrent.futures.ProcessPoolExecutor`): no scheduler to
    start, no ports to open; forked when this process has a single thread, so that they
    start in milliseconds with the shared data and the compiled engine inherited."""

    name = "processes"

    def __init__(self, workers: int, start_method: str | None = None):
        self.workers = worker_count(workers)
        self.start_method = start_method

    @contextmanager
    def open(self, shared, tasks: int):
        n = min(self.workers, max(1, tasks))
        key = uuid.uuid4().hex
        pool = cf.ProcessPoolExecutor(max_workers=n, mp_context=mp_context(self.start_method),
                                      initializer=_install, initargs=(key, shared))
        try:
            yield Session(pool, _InWorker(key), n)
        except BaseException:
            pool.shutdown(wait=False, cancel_futures=True)
            raise
        pool.shutdown(wait=True)


class DaskBackend(Backend):
    """A Dask cluster: ``client`` (a :class:`distributed.Client`) or a ``scheduler``
    address (connected to, and closed after). The shared data are scattered once to every
    worker; results come back to this process (the workers need no shared file system)."""

    name = "dask"

    def __init__(self, client=None, scheduler: str | None = None):
        self.client, self.scheduler = client, scheduler

    @contextmanager
    def open(self, shared, tasks: int):
        client = self.client if self.client is not None else _connect(self.scheduler)
        executor = client.get_executor(pure=False)
        try:
            n = max(1, sum(client.nthreads().values()))
            handle = client.scatter([shared], broadcast=True, hash=False)[0]     # one object, not its items
            yield Session(executor, handle, n)
        except BaseException:
            executor.shutdown(wait=False)                  # cancels what is left
            raise
        else:
            executor.shutdown(wait=True)
        finally:
            if self.client is None:
                client.close()


def _connect(scheduler):
    try:
        from distributed import Client
    except ImportError as exc:                # pragma: no cover - dependency
        raise InputError("scheduler", "running on a Dask cluster needs dask[distributed]") from exc
    try:
        return Client(scheduler, timeout="30s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise InputError("scheduler", f"cannot connect to {scheduler}: {exc}") from None


EXECUTORS = {"serial": SerialBackend, "processes": ProcessBackend, "dask": DaskBackend}
"""The backends by name."""


def get_executor(kind: str | None = None, *, workers=None, scheduler: str | None = None, client=None,
                 tasks: int | None = None, start_method: str | None = None,
                 fail_after: int | None = None) -> Backend:
    """The backend that runs a study's tasks.

    Parameters
    ----------
    kind : "serial", "processes", "dask", or None: "dask" with a ``client`` or a
        ``scheduler``, else "serial" with one worker or at most one task, else "processes"
    workers : local processes (default: :func:`default_workers`)
    scheduler, client : a Dask scheduler address or a :class:`distributed.Client`
    tasks : the number of tasks, when known
    start_method : (processes) a :mod:`multiprocessing` start method to use where the
        platform has it, instead of the choice of :func:`mp_context`
    fail_after : (serial only) fail every task after that many — a test hook

    Returns
    -------
    :class:`Backend` (its :meth:`~Backend.open` starts the executor)
    """
    n = worker_count(workers)
    if kind is None:
        if client is not None or scheduler is not None:
            kind = "dask"
        else:
            kind = "serial" if n == 1 or (tasks is not None and tasks <= 1) else "processes"
    if kind not in EXECUTORS:
        raise InputError("executor", f"must be one of {', '.join(EXECUTORS)}, got {kind!r}")
    if fail_after is not None and kind != "serial":
        raise InputError("executor", "fail_after is offered by the serial executor only")
    if kind == "serial":
        return SerialBackend(fail_after)
    if kind == "processes":
        return ProcessBackend(n, start_method)
    return DaskBackend(client, scheduler)


# ---- the shared data in local processes ------------------------------------------------

_SHARED: dict = {}


def _install(key: str, value):
    """Process initializer: keep the shared data under ``key``."""
    _SHARED[key] = value


def _installed(key: str):
    return _SHARED[key]


class _InWorker:
    """Handle of the shared data in a local process pool: pickled with a task, it
    unpickles in the worker as the data installed there at start."""

    def __init__(self, key: str):
        self.key = key

    def __reduce__(self):
        return _installed, (self.key,)


def mp_context(start_method: str | None = None):
    """``start_method`` where the platform has it; else ``fork`` when this process has one
    thread (workers start at once, the shared data and the compiled engine inherited);
    otherwise — forking a threaded process is unsafe — ``forkserver`` with rockflex
    preloaded, and ``spawn`` where neither exists (both import ``__main__`` again: a
    script needs the ``if __name__ == "__main__":`` guard)."""
    methods = multiprocessing.get_all_start_methods()
    if start_method in methods:
        return multiprocessing.get_context(start_method)
    if "fork" in methods and threading.active_count() == 1:
        return multiprocessing.get_context("fork")
    if "forkserver" in methods:
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload(["rockflex"])
        return ctx
    return multiprocessing.get_context("spawn")
