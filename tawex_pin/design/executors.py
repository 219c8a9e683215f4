"""Executors for population evaluation: serial, a local process pool, or dask.distributed.

Every executor here is a ``concurrent.futures.Executor``; :func:`~.evaluate.evaluate_designs`
takes any of them (or any other). dask is optional (``pip install 'tawex-pin[dask]'``):
:func:`dask_executor` connects to a running scheduler (``tawex design ... --scheduler
ADDRESS``) or starts a ``LocalCluster`` of ``workers`` single-threaded worker processes.
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable, Iterator
from concurrent.futures import Executor, Future, ProcessPoolExecutor
from contextlib import contextmanager
from typing import Any

from ..exceptions import DependencyError, ParameterError

__all__ = ["SerialExecutor", "dask_executor", "executor_for", "local_executor", "usable_cpus"]

#: Thread counts of the BLAS/OpenMP libraries in spawned workers (each worker is one task
#: stream; with the default one thread per core, two workers on two cores oversubscribe them:
#: measured on the 2-core machine, 200 wrists took 4.26 s with 2 workers against 3.56 s with one,
#: and 2.40 s against 4.25 s with one thread per worker). A variable the user has set is kept.
WORKER_THREADS_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
                      "MKL_NUM_THREADS": "1"}


def usable_cpus() -> int:
    """Cores this process may run on (its affinity mask where the OS has one, else all)."""
    if hasattr(os, "sched_getaffinity"):
        return max(1, len(os.sched_getaffinity(0)))
    return max(1, os.cpu_count() or 1)


class SerialExecutor(Executor):
    """Runs each task at submission, in this process (the reference for the others)."""

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future:
        """Run ``fn(*args, **kwargs)`` now; the returned future holds its result or error."""
        f: Future = Future()
        try:
            f.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # handed to the caller through the future
            f.set_exception(exc)
        return f


@contextmanager
def local_executor(workers: int) -> Iterator[Executor]:
    """A process pool of ``workers`` processes (spawned: no state inherited by fork), each with
    one BLAS/OpenMP thread unless the user set those (:data:`WORKER_THREADS_ENV`).

    Raises:
        ParameterError: ``workers`` < 1.
    """
    if isinstance(workers, bool) or int(workers) != workers or workers < 1:
        raise ParameterError("--workers", f"must be an integer >= 1, got {workers}")
    if workers == 1:
        yield SerialExecutor()
        return
    ctx = multiprocessing.get_context("spawn")
    # workers are spawned on demand while the pool is open: they inherit this environment (the
    # libraries of this process read theirs at import, so it is not changed by this)
    added = {k: v for k, v in WORKER_THREADS_ENV.items() if k not in os.environ}
    os.environ.update(added)
    pool = ProcessPoolExecutor(max_workers=int(workers), mp_context=ctx)
    try:
        yield pool
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
        for k in added:
            os.environ.pop(k, None)


def _import_distributed() -> Any:
    try:
        import distributed
    except ImportError as exc:
        raise DependencyError("dask execution needs dask.distributed: "
                              "pip install 'tawex-pin[dask]'") from exc
    return distributed


@contextmanager
def dask_executor(scheduler: str | None = None, workers: int = 2,
                  connect_timeout: float = 10.0) -> Iterator[Executor]:
    """A dask.distributed executor: on ``scheduler`` (an address), else a ``LocalCluster``.

    Args:
        scheduler: Scheduler address (``tcp://host:8786``); ``None`` starts a LocalCluster.
        workers: Worker processes of the LocalCluster (one thread each).
        connect_timeout: How long to try reaching ``scheduler`` [s], in (0, 600].

    Raises:
        DependencyError: dask.distributed is not installed.
        ParameterError: ``workers`` < 1, a timeout outside (0, 600] s, or a scheduler that
            cannot be reached.
    """
    distributed = _import_distributed()
    if isinstance(workers, bool) or int(workers) != workers or workers < 1:
        raise ParameterError("--workers", f"must be an integer >= 1, got {workers}")
    if not (isinstance(connect_timeout, (int, float)) and not isinstance(connect_timeout, bool)
            and 0.0 < connect_timeout <= 600.0):
        raise ParameterError("--scheduler-timeout", f"must lie in (0, 600] s, got "
                                                    f"{connect_timeout!r}")
    cluster = None
    try:
        if scheduler is None:
            cluster = distributed.LocalCluster(n_workers=int(workers), threads_per_worker=1,
                                               processes=True, dashboard_address=None)
            client = distributed.Client(cluster)
        else:
            try:
                client = distributed.Client(scheduler, timeout=f"{connect_timeout}s")
            except (OSError, TimeoutError) as exc:
                raise ParameterError("--scheduler", f"cannot reach dask scheduler "
                                                    f"{scheduler!r}: {exc}") from exc
        try:
            yield client.get_executor()
        finally:
            client.close()
    finally:
        if cluster is not None:
            cluster.close()


@contextmanager
def executor_for(workers: int = 1, scheduler: str | None = None, dask: bool = False,
                 connect_timeout: float = 10.0) -> Iterator[Executor]:
    """The executor the CLI options ask for.

    ``scheduler`` or ``dask``: :func:`dask_executor`; otherwise :func:`local_executor` (serial
    for one worker).
    """
    if scheduler is not None or dask:
        with dask_executor(scheduler, workers, connect_timeout) as ex:
            yield ex
    else:
        with local_executor(workers) as ex:
            yield ex
