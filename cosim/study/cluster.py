"""A study's points on dask.distributed: the cluster or the client of an existing one, the
FMUs shipped once to every worker, each result stored as it arrives, Ctrl-C a clean stop.

Each point is one task running :func:`execute_point` on a worker. The worker returns the
record, and this process (the client) writes it to the point store (:mod:`cosim.study.store`).
Workers therefore need no shared file system, only the project's Python packages.

Ctrl-C: the local cluster's workers are started with SIGINT ignored (an ignored signal
stays ignored in the processes they start), so a Ctrl-C in a terminal reaches only this
process. Its KeyboardInterrupt becomes :class:`StudyInterrupted`: the points in flight are
dropped, the finished ones are kept, and the cluster is closed with further Ctrl-C ignored.
"""

from __future__ import annotations

import contextlib
import logging
import os
import signal
import threading
import time
import traceback
from pathlib import Path

from .runners import StudyError, runner
from .store import write_point


class StudyInterrupted(Exception):
    """Ctrl-C during a study: the finished points are kept, the ones in flight dropped."""


def execute_point(runner_name: str, key: str, point: dict, fmus: dict | None = None) -> dict:
    """Run one point (on a worker); never raises: a failure comes back as a record."""
    t0 = time.perf_counter()
    try:
        metrics, series = runner(runner_name).call(point, fmus)
        status, error = "ok", ""
    except Exception as exc:  # noqa: BLE001 - the study records every failure and goes on
        metrics, series = {"stability_class": "failed"}, {}
        status = "failed"
        error = f"{type(exc).__name__}: {exc}\n" + traceback.format_exc(limit=3)
    return {"key": key, "params": point, "status": status, "error": error,
            "metrics": metrics, "series": series,
            "wall_s": time.perf_counter() - t0}


@contextlib.contextmanager
def sigint_ignored():
    """SIGINT ignored inside (in the main thread; elsewhere nothing changes)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


def connect(scheduler: str | None, n_workers: int | None, connect_timeout: float):
    """(client, cluster): a LocalCluster of single-threaded worker processes (which ignore
    SIGINT), or a client of the scheduler at that address (StudyError if it cannot be reached
    in time; cluster None)."""
    from dask.distributed import Client, LocalCluster

    if scheduler is None:
        with sigint_ignored():
            cluster = LocalCluster(n_workers=n_workers or os.cpu_count() or 1,
                                   threads_per_worker=1, processes=True, dashboard_address=":0",
                                   silence_logs=logging.ERROR)
        return Client(cluster), cluster
    try:
        return Client(scheduler, timeout=connect_timeout), None
    except (OSError, TimeoutError, ValueError) as exc:
        raise StudyError(f"cannot reach the Dask scheduler at {scheduler!r} within "
                         f"{connect_timeout:g} s ({type(exc).__name__}: {exc}); start one "
                         f"(dask scheduler) or check the address, or raise "
                         f"--connect-timeout") from None


def disconnect(client, cluster) -> None:
    with sigint_ignored():
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()


class PointPool:
    """Submits points to the client and stores each record as it arrives.

    ``submit(key, point)`` starts a point; iterating ``results()`` yields the records in the
    order they finish (points may be submitted while iterating). ``computed`` and
    ``failed`` count the stored records, ``in_flight`` the points not back yet.
    """

    def __init__(self, client, runner_name: str, pts: Path, fmus: dict, progress: bool,
                 total: int):
        from dask.distributed import as_completed

        self.client, self.runner, self.pts = client, runner_name, Path(pts)
        self.shipped = None
        if fmus:  # sent once to every worker as bytes
            blobs = {name: (Path(path).name, Path(path).read_bytes())
                     for name, path in fmus.items()}
            self.shipped = client.scatter(blobs, broadcast=True)
        self.computed = self.failed = 0
        self._futures = as_completed()
        self._pending: set[str] = set()
        self.bar = None
        if progress:
            from tqdm import tqdm

            self.bar = tqdm(total=total, desc="study", unit="point")

    @property
    def workers(self) -> int:
        """The number of points the cluster runs at once (its threads)."""
        return max(1, sum(self.client.nthreads().values()))

    @property
    def in_flight(self) -> int:
        return len(self._pending)

    def submit(self, key: str, point: dict) -> None:
        self._pending.add(key)
        self._futures.add(self.client.submit(execute_point, self.runner, key, point,
                                             self.shipped, key=f"point-{key}", pure=False))

    def results(self):
        for fut in self._futures:
            rec = fut.result()
            self._pending.discard(rec["key"])
            write_point(self.pts, rec)
            self.computed += 1
            self.failed += rec["status"] != "ok"
            if self.bar is not None:
                self.bar.update(1)
                self.bar.set_postfix(done=self.computed - self.failed, failed=self.failed)
            yield rec

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()

    def interrupted(self) -> StudyInterrupted:
        return StudyInterrupted(
            f"interrupted: {self.computed} point(s) of this run finished and are kept in "
            f"{self.pts}, {self.in_flight} in flight dropped; run the study again to resume")
