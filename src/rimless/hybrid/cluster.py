"""The Dask backend's cluster: a client on an existing scheduler or on a local cluster.

Shared by everything that runs independent tasks on Dask when asked (the parameter
sweeps, the terrain Monte Carlo): the backend options checked once (``check_backend``),
the client opened and closed (``dask_client``), a local cluster's start retried, Dask's
loggers quiet on an interrupt, its scratch space in a folder of our own, removed
afterwards. Light on imports: Dask loads when a client opens.
"""

from __future__ import annotations

import os
import shutil
import signal
import tempfile
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from rimless.hybrid.params import ParameterError, bounded_int, short_repr

__all__ = ["BackendError", "CLUSTER_TRIES", "BACKENDS", "check_backend", "dask_client",
           "local_cluster", "close_dask", "quiet_dask"]

BACKENDS = ("local", "dask")
# A local cluster's start is retried this often: a worker process killed (or failing)
# while the cluster starts would otherwise abort the run ("Nanny failed to start").
CLUSTER_TRIES = 3


class BackendError(RuntimeError):
    """The Dask backend could not start or lost its cluster (one line: why)."""


def check_backend(backend: Any, scheduler: Any, dask_workers: Any, workers: Any) -> None:
    """ParameterError unless the backend options name one backend consistently.

    ``backend`` one of ``BACKENDS``; ``workers`` (local threads, 1..4096) only with
    ``local``; ``scheduler`` (an address) or ``dask_workers`` (a local cluster's
    processes, at most 4 per core: beyond that only memory grows), not both, only with
    ``dask``. The scheduler's handshake is ``rimless.hybrid.scheduler.check_scheduler``.
    """
    if backend not in BACKENDS:
        raise ParameterError(f"backend: expected local|dask, received {short_repr(backend)}")
    for name, v in (("workers", workers), ("dask_workers", dask_workers)):
        if v is not None:
            bounded_int(name, v, 1, 4 * (os.cpu_count() or 1) if name == "dask_workers"
                        else 4096)
    if scheduler is not None and dask_workers is not None:
        raise ParameterError("scheduler and dask_workers: expected one of them, received "
                             "both")
    if workers is not None and backend == "dask":
        raise ParameterError("workers and backend 'dask': expected one of them (workers sets "
                             "the local backend's threads), received both")
    if (scheduler is not None or dask_workers is not None) and backend != "dask":
        raise ParameterError(f"backend: expected 'dask' with scheduler or dask_workers, "
                             f"received {backend!r}")


_LOGGERS = ("distributed", "tornado", "asyncio")


@contextmanager
def quiet_dask() -> Iterator[None]:
    """Dask's loggers at ERROR meanwhile, silent once an interrupt is on its way.

    Their shutdown after Ctrl-C or SIGTERM otherwise prints tens to hundreds of lines of
    tracebacks; restored afterwards.
    """
    import logging

    before = {n: logging.getLogger(n).level for n in _LOGGERS}
    try:
        for n in _LOGGERS:
            logging.getLogger(n).setLevel(logging.ERROR)
        yield
    except BaseException:
        for n in _LOGGERS:
            logging.getLogger(n).setLevel(logging.CRITICAL + 1)
        raise
    finally:
        for n, lv in before.items():
            logging.getLogger(n).setLevel(lv)


@contextmanager
def _children_ignore_sigint() -> Iterator[None]:
    """Processes started meanwhile ignore SIGINT (an ignored signal survives exec).

    Ctrl-C goes to the whole foreground process group, and each worker and nanny printed
    its own traceback. The main process alone handles it, and closes the cluster.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def local_cluster(n_workers: int, scratch: str):
    """A ``LocalCluster`` of ``n_workers`` one-thread processes, its start tried
    ``CLUSTER_TRIES`` times (``BackendError`` after)."""
    import logging

    from distributed import LocalCluster

    why = ""
    for _ in range(CLUSTER_TRIES):
        try:
            with _children_ignore_sigint():
                # the workers' warnings on an interrupt (tasks cancelled) are not ours
                # to show; their errors still are
                return LocalCluster(n_workers=n_workers, threads_per_worker=1,
                                    processes=True, local_directory=scratch,
                                    silence_logs=logging.ERROR,
                                    dashboard_address="127.0.0.1:0")  # None still binds :8787
        except (KeyboardInterrupt, MemoryError):
            raise
        except Exception as exc:  # noqa: BLE001 - a start that failed: tried again
            why = f"{type(exc).__name__}: {' '.join(str(exc).split())}"
    raise BackendError(f"the local Dask cluster of {n_workers} workers did not start in "
                       f"{CLUSTER_TRIES} tries (last: {why})")


@contextmanager
def dask_client(scheduler: str | None, dask_workers: int | None) -> Iterator[Any]:
    """A ``distributed.Client`` meanwhile: on ``scheduler``, else on a local cluster of
    ``dask_workers`` (default 2) processes; closed afterwards, quietly after an error.

    The workers' scratch space (spilled data, their files) is a folder of our own,
    removed afterwards: Dask leaves ``dask-scratch-space`` in $TMPDIR otherwise.
    """
    try:
        from distributed import Client
    except ImportError:  # pragma: no cover - optional extra
        raise ParameterError("backend dask: expected the optional dependency "
                             "'distributed' (pip install rimless[dask])") from None
    import dask

    from rimless.hybrid.scheduler import SCHEDULER_TIMEOUT

    scratch = tempfile.mkdtemp(prefix="rimless-dask-")
    cluster = client = None
    try:
        with quiet_dask(), dask.config.set({"temporary-directory": scratch}):
            if scheduler is None:
                cluster = local_cluster(dask_workers or 2, scratch)
                client = Client(cluster, timeout=f"{SCHEDULER_TIMEOUT}s")
            else:
                try:
                    client = Client(scheduler, timeout=f"{SCHEDULER_TIMEOUT}s")
                except (OSError, TimeoutError) as exc:
                    raise BackendError(f"scheduler {scheduler!r}: "
                                       f"{' '.join(str(exc).split())}") from None
            yield client
            close_dask(client, cluster)
            client = cluster = None
    finally:
        try:
            close_dask(client, cluster, quiet=True)
        finally:
            shutil.rmtree(scratch, ignore_errors=True)


def close_dask(client, cluster, quiet: bool = False) -> None:
    """Close the client and the local cluster.

    ``quiet`` (after an error or an interrupt): Dask's loggers silenced and its errors on
    the way out ignored.
    """
    import logging

    if client is None and cluster is None:
        return
    before = {n: logging.getLogger(n).level for n in _LOGGERS}
    if quiet:
        for n in _LOGGERS:
            logging.getLogger(n).setLevel(logging.CRITICAL + 1)
    try:
        for thing in (client, cluster):
            if thing is None:
                continue
            try:
                thing.close()
            except Exception:  # noqa: BLE001 - closing after a failure: nothing to add
                if not quiet:
                    raise
    finally:
        for n, lv in before.items():
            logging.getLogger(n).setLevel(lv)
