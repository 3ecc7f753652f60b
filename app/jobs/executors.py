"""Executors the coordinator hands work to, and the channel workers report through.

Workers never touch the database: a task's progress goes into the channel's queue and the
coordinator drains it; cancellation is a flag in the channel the task's progress callback checks.

- ``inline``: a thread pool inside the coordinator's process (tests; no pickling).
- ``process``: a ``ProcessPoolExecutor`` on a forkserver (spawn off Linux) context; the channel
  lives in a ``multiprocessing`` Manager so it pickles to the workers.
- ``dask``: ``distributed.Client(scheduler).get_executor()``; the channel is a named distributed
  ``Queue`` plus one distributed ``Event`` per cancelled job.
"""

from __future__ import annotations

import math
import multiprocessing
import os
import queue
import sys
import time
from collections.abc import Callable
from concurrent.futures import Executor, ProcessPoolExecutor, ThreadPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass

from app.config import Settings
from app.jobs.tasks import one_blas_thread, warm_up
from app.results import stored_payload


class JobCancelled(Exception):
    """Raised inside a task by its progress callback once the job is cancelled."""


# ---- channels ----------------------------------------------------------------------------------
@dataclass
class QueueChannel:
    """Progress queue plus cancel-flag mapping: local objects or Manager proxies (both pickle)."""

    progress_queue: object
    cancel_flags: object

    def report(self, job_id: str, fraction: float, message: str) -> None:
        self.progress_queue.put((job_id, fraction, message))

    def is_cancelled(self, job_id: str) -> bool:
        return bool(self.cancel_flags.get(job_id, False))

    # Coordinator side.
    def cancel(self, job_id: str) -> None:
        self.cancel_flags[job_id] = True

    def forget(self, job_id: str) -> None:
        self.cancel_flags.pop(job_id, None)

    def drain(self) -> list[tuple[str, float, str]]:
        items = []
        while True:
            try:
                items.append(self.progress_queue.get_nowait())
            except (queue.Empty, EOFError, OSError):
                return items


@dataclass
class DaskChannel:
    """The same interface over distributed's named ``Queue`` and ``Event`` (pickles by name)."""

    name: str

    def _client(self):
        import distributed

        return distributed.get_client()

    def _queue(self):
        import distributed

        return distributed.Queue(self.name, client=self._client())

    def _event(self, job_id: str):
        import distributed

        return distributed.Event(f"{self.name}-cancel-{job_id}", client=self._client())

    def report(self, job_id: str, fraction: float, message: str) -> None:
        self._queue().put((job_id, fraction, message))

    def is_cancelled(self, job_id: str) -> bool:
        return self._event(job_id).is_set()

    def cancel(self, job_id: str) -> None:
        self._event(job_id).set()

    def forget(self, job_id: str) -> None:
        self._event(job_id).clear()

    def drain(self) -> list[tuple[str, float, str]]:
        q = self._queue()
        size = q.qsize()
        return [tuple(item) for item in q.get(batch=size)] if size else []


# ---- what a worker runs ------------------------------------------------------------------------
# Progress reports and cancel checks cross processes (a Manager, a Dask scheduler round trip):
# a task may call back hundreds of times a second, so reports are passed on at most this often.
REPORT_INTERVAL = 0.2  # [s]


def run_job(task: Callable, job_id: str, well_config: dict, options: dict, channel):
    """Run ``task`` for ``job_id``; progress and cancellation go through ``channel``.

    Returns the payload as a ``StoredPayload``: encoding it here, in the worker, keeps the
    coordinator's process (often the web server's) from spending its time on large payloads.
    """
    last_report = -math.inf

    def progress(fraction: float, message: str = "") -> None:
        nonlocal last_report
        now = time.monotonic()
        if now - last_report < REPORT_INTERVAL and fraction < 1.0:
            return
        last_report = now
        if channel.is_cancelled(job_id):
            raise JobCancelled(job_id)
        channel.report(job_id, min(max(float(fraction), 0.0), 1.0), str(message)[:500])

    progress(0.0, "started")
    payload = task(well_config, options, progress)
    progress(1.0, "finished")
    return stored_payload(payload) if isinstance(payload, dict) else payload


def is_worker_crash(exc: BaseException) -> bool:
    """A crash of the worker rather than of the task: retry on a fresh worker."""
    return isinstance(exc, BrokenProcessPool) or type(exc).__name__ == "KilledWorker"


# ---- executor handles --------------------------------------------------------------------------
class ExecutorHandle:
    """An executor plus its channel; ``restart`` replaces a broken pool."""

    name = "base"

    def __init__(self, workers: int):
        self.workers = workers
        self.channel = self._make_channel()
        self.executor: Executor = self._make_executor()

    def _make_channel(self):
        raise NotImplementedError

    def _make_executor(self) -> Executor:
        raise NotImplementedError

    def submit(self, *args):
        return self.executor.submit(run_job, *args)

    def restart(self) -> None:
        self.executor.shutdown(wait=False, cancel_futures=True)
        self.executor = self._make_executor()

    def shutdown(self, wait: bool = True) -> None:
        self.executor.shutdown(wait=wait, cancel_futures=True)


class InlineExecutor(ExecutorHandle):
    name = "inline"

    def _make_channel(self):
        return QueueChannel(queue.SimpleQueue(), {})

    def _make_executor(self) -> Executor:
        return ThreadPoolExecutor(self.workers, thread_name_prefix="bds-inline")


# Worker processes run below the web server's priority: on a machine they share, page and API
# requests get the CPU first and a batch takes what is left.
WORKER_NICENESS = 10


def _start_worker() -> None:
    """Process-pool initializer: lower this worker's priority, one BLAS thread, then load the
    kernels."""
    if hasattr(os, "nice"):
        os.nice(WORKER_NICENESS)
    one_blas_thread()
    warm_up()


def _process_context():
    return multiprocessing.get_context("forkserver" if sys.platform == "linux" else "spawn")


class ProcessExecutor(ExecutorHandle):
    name = "process"

    def _make_channel(self):
        self._manager = _process_context().Manager()
        return QueueChannel(self._manager.Queue(), self._manager.dict())

    def _make_executor(self) -> Executor:
        return ProcessPoolExecutor(
            self.workers, mp_context=_process_context(), initializer=_start_worker
        )

    def shutdown(self, wait: bool = True) -> None:
        super().shutdown(wait)
        self._manager.shutdown()


class DaskExecutor(ExecutorHandle):
    name = "dask"

    def __init__(self, workers: int, scheduler: str | None):
        import distributed

        # Without an address, a LocalCluster in this process (tests and single machines).
        self.client = (
            distributed.Client(scheduler)
            if scheduler
            else distributed.Client(
                n_workers=workers, threads_per_worker=1, processes=False, dashboard_address=None
            )
        )
        super().__init__(workers)

    def _make_channel(self):
        return DaskChannel(f"bds-progress-{id(self):x}")

    def _make_executor(self) -> Executor:
        return self.client.get_executor(pure=False)

    def restart(self) -> None:
        # The scheduler replaces dead workers itself; a new executor forgets the lost futures.
        self.executor.shutdown(wait=False)
        self.executor = self._make_executor()

    def shutdown(self, wait: bool = True) -> None:
        self.executor.shutdown(wait=wait)
        self.client.close()


def make_executor(settings: Settings) -> ExecutorHandle:
    """The executor ``settings.executor`` names, sized ``settings.workers``."""
    if settings.executor == "inline":
        return InlineExecutor(settings.workers)
    if settings.executor == "process":
        return ProcessExecutor(settings.workers)
    return DaskExecutor(settings.workers, settings.dask_scheduler)
