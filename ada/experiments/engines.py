"""Where cells run: in this process, in local worker processes, or on a Dask cluster.

One narrow interface: ``submit(fn, *args) -> handle``, ``wait_any(handles) -> done handles``,
``result(handle)``; a context manager that starts and stops what it needs.

- ``sequential`` — in this process, one after another (tests, debugging);
- ``local`` — ``concurrent.futures.ProcessPoolExecutor`` (fork on Linux; default 2 workers);
- ``dask`` — ``dask.distributed``: an existing scheduler (``scheduler="tcp://host:8786"``) or a
  ``LocalCluster(processes=True, n_workers=workers, threads_per_worker=1)``. Optional extra: needs
  ``distributed`` installed; the workers must be able to import ``ada`` and see the experiment
  directory (a shared file system).
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
from typing import Any, Callable, Iterable

from ada.errors import ConfigError

ENGINE_NAMES = ("sequential", "local", "dask")


class _Done:
    """The handle of a call that already ran."""

    __slots__ = ("value", "error")

    def __init__(self, value: Any = None, error: BaseException | None = None):
        self.value, self.error = value, error


class SequentialEngine:
    name = "sequential"

    def __enter__(self) -> "SequentialEngine":
        return self

    def __exit__(self, *exc) -> None:
        return None

    def submit(self, fn: Callable, *args) -> _Done:
        try:
            return _Done(fn(*args))
        except Exception as e:  # reported as the cell's error by the runner
            return _Done(error=e)

    def wait_any(self, handles: Iterable[_Done]) -> list[_Done]:
        return list(handles)

    def result(self, handle: _Done) -> Any:
        if handle.error is not None:
            raise handle.error
        return handle.value


class LocalEngine:
    name = "local"

    def __init__(self, workers: int = 2):
        self.workers = workers
        self._pool: cf.ProcessPoolExecutor | None = None

    def __enter__(self) -> "LocalEngine":
        methods = multiprocessing.get_all_start_methods()
        # fork: the children inherit the imported modules (spawn would re-import the caller's __main__)
        ctx = multiprocessing.get_context("fork" if "fork" in methods else None)
        self._pool = cf.ProcessPoolExecutor(max_workers=self.workers, mp_context=ctx)
        return self

    def __exit__(self, *exc) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)

    def submit(self, fn: Callable, *args) -> cf.Future:
        return self._pool.submit(fn, *args)

    def wait_any(self, handles: Iterable[cf.Future]) -> list[cf.Future]:
        done, _ = cf.wait(list(handles), return_when=cf.FIRST_COMPLETED)
        return sorted(done, key=id)

    def result(self, handle: cf.Future) -> Any:
        return handle.result()


class DaskEngine:
    name = "dask"

    def __init__(self, workers: int = 2, scheduler: str | None = None):
        try:
            import distributed  # noqa: F401
        except ImportError:
            raise ConfigError("engine 'dask' needs dask.distributed: pip install 'ada-operators[dask]' "
                              "(or pip install distributed)") from None
        self.workers, self.scheduler = workers, scheduler
        self._client = None
        self._cluster = None

    def __enter__(self) -> "DaskEngine":
        import dask
        from distributed import Client, LocalCluster

        # generous connection timeouts: on a loaded machine a worker process may take longer than
        # Dask's 30 s default to start and connect (a timeout decides no result: it fails the run)
        with dask.config.set({"distributed.comm.timeouts.connect": "300s", "distributed.comm.timeouts.tcp": "300s",
                              "distributed.deploy.lost-worker-timeout": "300s"}):
            if self.scheduler:
                self._client = Client(self.scheduler, timeout="300s")
            else:
                self._cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1, processes=True,
                                             dashboard_address=None, silence_logs=40, death_timeout="300s")
                self._client = Client(self._cluster, timeout="300s")
        return self

    def __exit__(self, *exc) -> None:
        if self._client is not None:
            self._client.close()
        if self._cluster is not None:
            self._cluster.close()

    def submit(self, fn: Callable, *args):
        return self._client.submit(fn, *args, pure=False)

    def wait_any(self, handles):
        from distributed import wait

        done, _ = wait(list(handles), return_when="FIRST_COMPLETED")
        return sorted(done, key=lambda f: f.key)

    def result(self, handle) -> Any:
        return handle.result()


def make_engine(name: str, workers: int = 2, scheduler: str | None = None):
    if name == "sequential":
        return SequentialEngine()
    if name == "local":
        return LocalEngine(workers)
    if name == "dask":
        return DaskEngine(workers, scheduler)
    if name == "ray":
        raise ConfigError("engine 'ray' is not implemented; use 'dask' (pip install distributed) or 'local'")
    raise ConfigError(f"unknown engine {name!r} (known: {', '.join(ENGINE_NAMES)})")


__all__ = ["DaskEngine", "ENGINE_NAMES", "LocalEngine", "SequentialEngine", "make_engine"]
