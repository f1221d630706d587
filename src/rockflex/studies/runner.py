"""Run a plan: reuse the chunks already in its store, compute the missing ones on an
executor, and write each as it arrives (by this process: the workers need no shared file
system); the progress bar and the run information."""
from __future__ import annotations

import time

import numpy as np

from .executors import Backend, get_executor, worker_count
from .plan import Plan
from .store import ChunkStore
from .tasks import ChunkJob, run_chunk

__all__ = ["execute", "progress_bar"]


def execute(plan: Plan, records, *, folder=None, executor: Backend | None = None, workers=None,
            scheduler=None, client=None, progress: bool = False,
            description: str = "sweep") -> tuple[dict, dict]:
    """Run every chunk of ``plan`` not already in ``folder``.

    Parameters
    ----------
    plan : the :class:`~rockflex.studies.plan.Plan`;  records : its record set
    folder : the chunk folder (None: in memory only)
    executor : a :class:`~rockflex.studies.executors.Backend`, or None: the one
        :func:`~rockflex.studies.executors.get_executor` picks for ``workers``,
        ``scheduler``, ``client`` and the missing chunks
    progress : show a progress bar (rich, on stderr);  description : its label

    Returns
    -------
    (flat results: name → array over every unit of the plan, run information: ``sweep_id``,
    ``units``, ``chunks``, ``computed_chunks``, ``reused_chunks``, ``backend``, ``workers``,
    ``seconds``, ``rate`` [units/s of this run, None if it computed nothing])
    """
    t_start = time.perf_counter()
    store = None if folder is None else ChunkStore(folder, plan)
    results = {} if store is None else store.finished()
    reused = len(results)
    missing = [cid for cid in range(plan.n_chunks) if cid not in results]
    done_units = sum(plan.chunk_units(c) for c in results)
    n_workers = worker_count(workers)
    backend, computed = "none", 0
    if missing:
        if executor is None:
            executor = get_executor(workers=n_workers, scheduler=scheduler, client=client, tasks=len(missing))
        backend = executor.name
        unit = "analyses" if plan.kind == "response" else "searches"
        with executor.open(ChunkJob(plan, tuple(records)), len(missing)) as session:
            n_workers = session.workers
            arriving = session.results(run_chunk, missing)     # pools start their workers here
            with progress_bar(progress, unit) as bar:
                task = bar.add_task(description, total=plan.n_units, completed=done_units)
                for cid, data in arriving:
                    if store is not None:
                        store.write(cid, data)
                    results[cid] = data
                    computed += 1
                    bar.advance(task, plan.chunk_units(cid))
    flat = {}
    if plan.n_chunks:
        for name in results[0]:
            flat[name] = np.concatenate([results[c][name] for c in range(plan.n_chunks)])
    seconds = time.perf_counter() - t_start
    new_units = plan.n_units - done_units
    info = {"sweep_id": plan.sweep_id, "units": plan.n_units, "chunks": plan.n_chunks,
            "computed_chunks": computed, "reused_chunks": reused, "backend": backend,
            "workers": {"none": 0, "serial": 1}.get(backend, n_workers), "seconds": seconds,
            "rate": new_units / seconds if new_units and seconds > 0 else None}
    return flat, info


def progress_bar(enabled: bool, unit: str):
    """A rich progress bar on stderr with the count done and the rate in ``unit``/s."""
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        ProgressColumn,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )
    from rich.text import Text

    class Rate(ProgressColumn):
        def render(self, task):
            speed = task.finished_speed or task.speed
            return Text("" if speed is None else f"{speed:,.0f} {unit}/s", style="progress.data.speed")

    return Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), Rate(),
                    TimeElapsedColumn(), TimeRemainingColumn(), console=Console(stderr=True),
                    disable=not enabled, transient=False)
