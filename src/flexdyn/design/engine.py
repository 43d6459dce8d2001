"""Running design points on dask.distributed: the parametrised description, the chunks, the cluster.

A design point is a set of parameter values; a worker loads the description with them
(:meth:`flexdyn.mechanism.Template.load`: loading and validation), evaluates the outputs asked for
(:func:`flexdyn.design.outputs.evaluate`) and sends back only those numbers, or the reason the design is invalid
(the :class:`~flexdyn.errors.InputError` text): meshes and models stay in the worker. Points travel in chunks,
one task each, so that the scheduler's per-task cost (about a millisecond) stays small against the work of a
chunk; :func:`chunk_size` picks it. Each task runs with one BLAS thread (threadpoolctl), so that one worker
process per core does not oversubscribe the cores. The workers of a local cluster import the loader and the PRB
model as soon as they start (while this process reads the description) and run without dask's statistical
profiler (10-15 % of a PRB design's CPU).

:func:`cluster` is a local cluster by default (one single-threaded worker process per core, no dashboard) or a
client of an existing scheduler (``tcp://HOST:8786``, started with ``dask scheduler`` and ``dask worker``).
A run small enough that a local cluster would take longer to start than its designs take serially
(:func:`in_process`) runs them in this process instead, through the same :func:`evaluate_chunk` the workers run
(:func:`run_in_process`), so the outputs are the same bit for bit.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import logging
import math
import os
import threading
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .._version import __version__
from ..errors import InputError
from .outputs import evaluate

__all__ = ["IN_PROCESS_BUDGET", "PointResult", "chunk_size", "cluster", "estimated_serial_time", "evaluate_chunk",
           "in_process", "n_workers", "run_in_process", "run_points", "study_key", "template_of"]

#: Per-point work of a PRB design below which points are grouped into chunks (s, measured: ~15 ms each).
_PRB_POINTS_PER_CHUNK = 64

#: Serial cost of one design by analysis (s), an upper estimate: PRB 3.8 ms measured on a quiet machine
#: (bench/sweep.py --only profile, docs/design.md; 15 ms at a load of 8 on 2 cores), FE 0.36 s at 2 elements
#: across the neck (bench/sweep.py --only fem) and a few times that at the default 4.
_SERIAL_SECONDS = {"prb": 4e-3, "fem": 2.0}

#: Estimated serial time (s) up to which a run without an explicit cluster stays in this process. A local cluster
#: costs, before and after its designs, its start (1.0 s on a quiet 2-core machine, bench/sweep.py --only prb; 3.5 s
#: loaded), its workers' imports (about 1 s, meanwhile) and its shutdown (about 0.5 s), and two workers at best
#: halve the rest: under twice that cost, 5 s of serial work, it cannot finish first. (Measured at a load of 8.6:
#: tolerance's 835 designs of --samples 64, 12.2 s in-process against 21.5 s on the local cluster.)
IN_PROCESS_BUDGET = 5.0

#: The environment of local worker processes: one BLAS/OpenMP thread each.
_ONE_THREAD = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}

#: Held while a worker process imports the modules of an evaluation: by the warm-up (on the worker's event-loop
#: thread, which also unpickles what arrives) and by a chunk (on a task thread), so that no module is ever
#: imported by two threads at once (importing a package from two threads can fail: KeyError: 'flexdyn.mechanism').
_IMPORTING = threading.Lock()


@dataclass(frozen=True)
class PointResult:
    """What a worker sends back for one design point.

    Parameters
    ----------
    index : int
        The point's position in the design.
    values : tuple of float or None
        The outputs in the order asked, SI (None for an invalid design).
    error : str or None
        Why the design is invalid (the InputError text), else None.
    """

    index: int
    values: tuple[float, ...] | None
    error: str | None = None


def template_of(source: Any, hinge_model: str | None = None):
    """The parametrised description of ``source``: a Template as it is, else a file or example name loaded.

    Parameters
    ----------
    source : Template, str or Path
        A :func:`flexdyn.mechanism.template`, a TOML file or a shipped example's name.
    hinge_model : str, optional
        Overrides the description's hinge model.

    Returns
    -------
    Template
        With ``parameters`` (SI defaults), ``units`` (SI unit text) and ``load(overrides)``.
    """
    from ..mechanism import template

    if hasattr(source, "load") and hasattr(source, "parameters"):
        return source
    return template(source, hinge_model=hinge_model)


def _source_text(template) -> str:
    """What a resume must find unchanged in the description: its file's text and its resolved defaults."""
    text = ""
    with contextlib.suppress(OSError, TypeError, ValueError):
        text = Path(template.where).read_text()
    resolved = template.resolved() if hasattr(template, "resolved") else repr(template)
    return text + json.dumps(resolved, sort_keys=True, default=str)


def study_key(template, **what: Any) -> str:
    """A hash of everything that decides a study's results: the description's text and parameters, the
    keyword arguments (the design, the outputs, the options) and the flexdyn version.

    Parameters
    ----------
    template : Template
        The parametrised description.
    **what
        JSON-serialisable arguments of the study.

    Returns
    -------
    str
        A SHA-256 hex digest.
    """
    from ..outputs import jsonable

    text = json.dumps({"source": _source_text(template), "parameters": dict(template.parameters),
                       "hinge_model": getattr(template, "hinge_model", None), "version": __version__,
                       **jsonable(what)}, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def evaluate_chunk(template, fixed: Mapping[str, Any], names: Sequence[str], indices: Sequence[int],
                   points: Sequence[Sequence[float]], outputs: Sequence[str], analysis: str,
                   options: Mapping[str, Any]) -> list[PointResult]:
    """Load and evaluate the design points of one chunk (what a worker runs), with one BLAS thread.

    Parameters
    ----------
    template : Template
        The parametrised description.
    fixed : mapping
        Overrides common to every point (``--set``).
    names : sequence of str
        The varied parameters.
    indices : sequence of int
        The points' positions in the design.
    points : sequence of sequence of float
        Their values of ``names``, SI.
    outputs : sequence of str
        Output names (:data:`flexdyn.design.outputs.OUTPUTS`).
    analysis : {"prb", "fem"}
        The analysis.
    options : mapping
        Options of :func:`flexdyn.design.outputs.evaluate`.

    Returns
    -------
    list of PointResult
        An invalid design is a result with its reason, never an exception.
    """
    from threadpoolctl import threadpool_limits

    _import_evaluation()
    results = []
    with threadpool_limits(1):
        for index, values in zip(indices, points, strict=True):
            try:
                mech = template.load({**fixed, **dict(zip(names, map(float, values), strict=True))})
                got = evaluate(mech, outputs, analysis, **options)
                results.append(PointResult(int(index), tuple(got[n] for n in outputs)))
            except InputError as error:
                results.append(PointResult(int(index), None, str(error)))
    return results


def estimated_serial_time(n_points: int, analysis: str) -> float:
    """The serial time of ``n_points`` designs in one process, s: an upper estimate per design by analysis.

    Parameters
    ----------
    n_points : int
        Designs to run.
    analysis : {"prb", "fem"}
        The analysis.

    Returns
    -------
    float

    Examples
    --------
    >>> estimated_serial_time(3, "prb")
    0.012
    """
    return n_points * _SERIAL_SECONDS.get(analysis, _SERIAL_SECONDS["fem"])


def in_process(n_points: int, analysis: str) -> bool:
    """Whether ``n_points`` designs are cheaper in this process than on a new local cluster: their estimated serial
    time is at most :data:`IN_PROCESS_BUDGET`.

    Parameters
    ----------
    n_points : int
        Designs to run.
    analysis : {"prb", "fem"}
        The analysis.

    Returns
    -------
    bool

    Examples
    --------
    >>> in_process(3, "prb"), in_process(10_000, "prb"), in_process(16, "fem")
    (True, False, False)
    """
    return estimated_serial_time(n_points, analysis) <= IN_PROCESS_BUDGET


def run_in_process(template, fixed: Mapping[str, Any], names: Sequence[str], points: Mapping[int, Sequence[float]],
                   outputs: Sequence[str], analysis: str, options: Mapping[str, Any], *, chunk: int | None = None,
                   on_results: Callable[[list[PointResult]], None] | None = None) -> list[PointResult]:
    """Evaluate ``points`` in this process, chunk by chunk, through :func:`evaluate_chunk` (what a worker runs, so
    the outputs equal a cluster's bit for bit), calling ``on_results`` after each chunk.

    Parameters
    ----------
    template, fixed, names, points, outputs, analysis, options, chunk, on_results
        As for :func:`run_points`.

    Returns
    -------
    list of PointResult
        In the order of ``points``.
    """
    indices = list(points)
    size = chunk or chunk_size(len(indices), 1, analysis)
    done: list[PointResult] = []
    for part in (indices[k:k + size] for k in range(0, len(indices), size)):
        results = evaluate_chunk(template, dict(fixed), list(names), part, [list(points[i]) for i in part],
                                 list(outputs), analysis, dict(options))
        done.extend(results)
        if on_results is not None:
            on_results(results)
    return done


def chunk_size(n_points: int, n_workers: int, analysis: str) -> int:
    """Points per task: FE points alone (seconds each); PRB points in chunks of at most 64 (~1 s of work), at
    least four chunks per worker so that the load balances and results stream.

    Parameters
    ----------
    n_points : int
        Points to run.
    n_workers : int
        Worker threads of the cluster.
    analysis : {"prb", "fem"}
        The analysis.

    Returns
    -------
    int
    """
    if analysis == "fem" or n_points <= 0:
        return 1
    return max(1, min(_PRB_POINTS_PER_CHUNK, math.ceil(n_points / (4 * max(n_workers, 1)))))


@contextlib.contextmanager
def cluster(scheduler: str | None = None, workers: int | None = None) -> Iterator[Any]:
    """A dask.distributed client: of the scheduler at ``scheduler``, else of a new local cluster.

    Parameters
    ----------
    scheduler : str, optional
        Address of a running scheduler (``tcp://HOST:8786``).
    workers : int, optional
        Worker processes of the local cluster (default: one per core), each single-threaded.

    Yields
    ------
    distributed.Client
    """
    from distributed import Client

    if scheduler is not None and workers is not None:
        raise InputError("workers: a cluster of its own is given by scheduler; do not give workers too",
                         parameter="workers")
    if scheduler is not None:
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError) as error:
            raise InputError(f"scheduler={scheduler!r}: cannot reach it ({error})", parameter="scheduler") \
                from None
        with client:
            yield client
        return
    n = workers if workers is not None else (os.cpu_count() or 1)
    if n < 1:
        raise InputError(f"workers={n}: must be >= 1", parameter="workers")
    # no dashboard; the scheduler's small HTTP server (health checks) on a free local port, not 8787 (which a
    # second cluster on the machine would find taken, and warn). No statistical profiler in the workers: its
    # thread samples the task's stack every 10 ms, 10-15 % of the CPU of a PRB design (measured: the worker
    # process's CPU time against its task thread's); the config reaches the workers as they start, and so does
    # the preload that has them ignore the terminal's Ctrl-C (this process stops them).
    config = {"distributed.worker.profile.enabled": False, "distributed.worker.preload": [_IGNORE_SIGINT]}
    local = _start_local(n, config)
    try:
        with Client(local) as client:
            _warm_workers(client)
            yield client
    except BaseException:
        _close_quietly(local)
        raise
    local.close()


def _start_local(n: int, config: Mapping[str, Any]):
    """A LocalCluster of ``n`` single-threaded worker processes; interrupted while it starts, the half-started
    cluster is closed here, quietly (else dask's exit hook closes it and prints the traceback of its failure)."""
    import dask
    from distributed import LocalCluster
    from distributed.deploy.spec import SpecCluster

    before = set(SpecCluster._instances)
    try:
        with dask.config.set(config):
            return LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                                scheduler_kwargs={"dashboard_address": "127.0.0.1:0"}, silence_logs=logging.ERROR,
                                env=_ONE_THREAD)
    except BaseException:
        for started in set(SpecCluster._instances) - before:
            _close_quietly(started)
        raise


#: A worker's preload (the text of a script): ignore SIGINT, which a terminal's Ctrl-C sends to every process of
#: the group; a worker it killed would be restarted by its nanny and log errors while the cluster shuts down.
_IGNORE_SIGINT = ("import signal, threading\n"
                  "if threading.current_thread() is threading.main_thread():\n"
                  "    signal.signal(signal.SIGINT, signal.SIG_IGN)\n")


def _close_quietly(local) -> None:
    """Close the local cluster after an interrupt or an error with every log record held back (dask logs the
    cancelled tasks and the closing comms at ERROR), and without letting a failure of the close replace the
    exception that stopped the run."""
    previous = logging.root.manager.disable
    logging.disable(logging.CRITICAL)
    try:
        with contextlib.suppress(Exception):
            local.close(timeout=10)
    finally:
        logging.disable(previous)


def _warm_workers(client) -> None:
    """Have every worker import what a design needs while this process prepares the study (reads the
    description, checks the nominal design), instead of in its first chunk: on the worker's event-loop thread
    (``client.run``), not as a task, so that it never imports while that thread unpickles the template."""
    client.run(_warm_imports, wait=False)


async def _warm_imports() -> None:
    """:func:`_import_evaluation` as a coroutine: ``client.run(..., wait=False)`` takes only coroutines (run in
    the background on the worker's event loop)."""
    _import_evaluation()


def _import_evaluation() -> None:
    """Import the loader and the PRB model (a second of a worker's first design otherwise), one thread at a time."""
    with _IMPORTING:
        from .. import prb
        from ..mechanism import template

    del prb, template


def n_workers(client) -> int:
    """Worker threads of the cluster behind ``client`` (at least 1).

    Parameters
    ----------
    client : distributed.Client
        A connected client.

    Returns
    -------
    int
    """
    return max(1, sum(w.get("nthreads", 1) for w in client.scheduler_info()["workers"].values()))


def run_points(client, template, fixed: Mapping[str, Any], names: Sequence[str],
               points: Mapping[int, Sequence[float]], outputs: Sequence[str], analysis: str,
               options: Mapping[str, Any], *, chunk: int | None = None,
               on_results: Callable[[list[PointResult]], None] | None = None) -> list[PointResult]:
    """Evaluate ``points`` (index -> values) on the cluster, chunk by chunk, calling ``on_results`` with each
    chunk's results as it finishes.

    Parameters
    ----------
    client : distributed.Client
        From :func:`cluster`.
    template, fixed, names, outputs, analysis, options
        As for :func:`evaluate_chunk`.
    points : mapping of int to sequence of float
        The points to run by index.
    chunk : int, optional
        Points per task (default :func:`chunk_size`).
    on_results : callable, optional
        Called in this process with each finished chunk's list of :class:`PointResult`.

    Returns
    -------
    list of PointResult
        In the order they finished.
    """
    from distributed import as_completed

    indices = list(points)
    size = chunk or chunk_size(len(indices), n_workers(client), analysis)
    [shared] = client.scatter([template], broadcast=True, hash=False)
    futures = [client.submit(evaluate_chunk, shared, dict(fixed), list(names), part,
                             [list(points[i]) for i in part], list(outputs), analysis, dict(options), pure=False)
               for part in (indices[k:k + size] for k in range(0, len(indices), size))]
    done: list[PointResult] = []
    try:
        for future in as_completed(futures):
            results = future.result()
            done.extend(results)
            if on_results is not None:
                on_results(results)
    finally:
        client.cancel(futures)
    return done
