"""Where a sweep's runs execute: a local process pool (:func:`local_executor`) or
``dask.distributed`` (:func:`dask_executor`), with BLAS/OpenMP pinned to one thread per worker
(:func:`pin_threads`). Any ``concurrent.futures.Executor`` will do for ``sgim.sweep.run_sweep``.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import re
from collections.abc import Iterator
from concurrent.futures import Executor, ProcessPoolExecutor
from pathlib import Path
from typing import Any

from threadpoolctl import threadpool_limits

from sgim.config import ConfigError

#: environment variables that cap the threads of BLAS/OpenMP libraries in worker processes
THREAD_ENV_VARS = (
    "OMP_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "MKL_NUM_THREADS",
    "VECLIB_MAXIMUM_THREADS",
    "NUMEXPR_NUM_THREADS",
    "BLIS_NUM_THREADS",
)


def pin_threads() -> None:
    """Cap BLAS/OpenMP threads to 1 in this process (process-pool initializer).

    Sets the usual environment variables (read by libraries loaded later and by subprocesses) and
    limits the pools of libraries already loaded (``threadpoolctl``). The process
    pool also starts its workers with these variables set (``local_executor``), so that BLAS reads
    them when numpy is first imported.
    """
    for var in THREAD_ENV_VARS:
        os.environ[var] = "1"
    threadpool_limits(1)


@contextlib.contextmanager
def thread_env() -> Iterator[None]:
    """Set ``THREAD_ENV_VARS`` to 1 (unless the user set them) while worker processes start."""
    saved = {v: os.environ.get(v) for v in THREAD_ENV_VARS}
    for var in THREAD_ENV_VARS:
        os.environ.setdefault(var, "1")
    try:
        yield
    finally:
        for var, value in saved.items():
            if value is None:
                os.environ.pop(var, None)
            else:
                os.environ[var] = value


def local_executor(workers: int | None = None) -> ProcessPoolExecutor:
    """A process pool of ``workers`` (default: CPU count) spawned processes, BLAS pinned to 1.

    ``spawn`` (not ``fork``) so that workers import numpy afresh, with the thread variables set,
    and inherit no threads or locks from the parent (rich's progress thread, dask's loop).
    """
    n = workers if workers is not None else (os.cpu_count() or 1)
    if n < 1:
        raise ConfigError(f"workers: must be >= 1, got {n}")
    return ProcessPoolExecutor(
        max_workers=n, mp_context=multiprocessing.get_context("spawn"), initializer=pin_threads
    )


_SCHEDULER_ADDRESS = re.compile(
    r"(?:(?P<protocol>tcp|tls|ucx|ws|wss)://)?(?P<host>\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+)"
    r"(?::(?P<port>[0-9]{1,5}))?"
)


def check_scheduler_address(address: str) -> str:
    """``address`` if it is a dask scheduler address (``tcp://host:port``, ``tls://host:port``,
    ``host:port``), else ``ConfigError``."""
    m = _SCHEDULER_ADDRESS.fullmatch(address)
    if m is None or (m["port"] is not None and not 0 < int(m["port"]) < 65536):
        raise ConfigError(
            f"scheduler: expected an address like tcp://host:8786 or tls://host:8786, "
            f"got {address!r}"
        )
    return address


def tls_security(ca_file: str | None, cert: str | None, key: str | None) -> Any:
    """A ``distributed.Security`` requiring TLS with the given client files (all three or
    none; None: dask's configuration, ``distributed.comm.tls.*``, decides)."""
    given = [f for f in (ca_file, cert, key) if f is not None]
    if not given:
        return None
    if len(given) != 3:
        raise ConfigError("tls: give --tls-ca-file, --tls-cert and --tls-key together")
    for name, f in (("tls_ca_file", ca_file), ("tls_cert", cert), ("tls_key", key)):
        if not Path(str(f)).is_file():
            raise ConfigError(f"{name}: file not found: {f}")
    from distributed.security import Security

    return Security(
        tls_ca_file=ca_file, tls_client_cert=cert, tls_client_key=key, require_encryption=True
    )


@contextlib.contextmanager
def dask_executor(
    scheduler: str | None = None,
    *,
    local_cluster: bool = False,
    workers: int | None = None,
    security: Any = None,
) -> Iterator[tuple[Executor, str]]:
    """A ``dask.distributed`` executor: on the cluster at ``scheduler`` (``tcp://host:port`` or
    ``tls://host:port`` with ``security``, a ``distributed.Security``), or on a ``LocalCluster``
    of ``workers`` single-threaded worker processes (``local_cluster``).

    Workers must import the same ``sgim`` and see the sweep's output directory (a shared file
    system on a cluster). Dask's nannies start workers with ``OMP_NUM_THREADS=1`` and friends;
    :func:`pin_threads` is also run on every worker. Closes what it opened.
    """
    if (scheduler is None) == (not local_cluster):
        raise ConfigError("scheduler: give either a scheduler address or local_cluster, not both")
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise ConfigError(
            "scheduler: dask.distributed is not installed (pip install 'sgim[dask]')"
        ) from None
    with contextlib.ExitStack() as stack:
        if local_cluster:
            n = workers if workers is not None else (os.cpu_count() or 1)
            if n < 1:
                raise ConfigError(f"workers: must be >= 1, got {n}")
            cluster = stack.enter_context(
                LocalCluster(
                    n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None
                )
            )
            client = stack.enter_context(Client(cluster))
            label = f"dask LocalCluster ({n} workers)"
        else:
            assert scheduler is not None
            check_scheduler_address(scheduler)
            if scheduler.startswith("tls://") and security is None:
                from distributed.security import Security

                if Security().get_connection_args("client").get("ssl_context") is None:
                    raise ConfigError(
                        f"scheduler: {scheduler} needs TLS certificates: give --tls-ca-file, "
                        "--tls-cert and --tls-key, or dask's distributed.comm.tls settings"
                    )
            try:
                client = stack.enter_context(Client(scheduler, timeout="30s", security=security))
            except (OSError, ValueError, TypeError) as exc:  # TimeoutError is an OSError
                raise ConfigError(f"scheduler: cannot reach {scheduler}: {exc}") from None
            label = f"dask {scheduler}"
        client.run(pin_threads)
        yield client.get_executor(pure=False), label


def stop_pool(pool: Executor) -> None:
    """Cancel what has not started and end the pool's workers now (their runs resume later)."""
    procs = dict(getattr(pool, "_processes", None) or {})  # ProcessPoolExecutor's workers
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in procs.values():
        if proc.is_alive():
            proc.terminate()


__all__ = [
    "check_scheduler_address",
    "dask_executor",
    "local_executor",
    "pin_threads",
    "stop_pool",
    "thread_env",
    "tls_security",
]
