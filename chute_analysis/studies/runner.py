"""The run engine: a study's runs on Dask workers, in batches, streamed back as rows.

Where the runs go
    :func:`open_client` starts an embedded ``distributed.LocalCluster`` (processes, one
    thread each, one worker per core unless told, no dashboard, bound to 127.0.0.1) that
    lives as long as the command, or connects to an existing scheduler
    (``tcp://HOST:PORT``): the same code either way. Connecting to a scheduler means
    running code on its workers and accepting what they send back: use your own cluster.

How they go
    A *plan* (a picklable object with ``row(key) -> dict`` and ``crash_row(key, message)``)
    is sent to the workers once; the runs are then submitted as batches of keys, a few
    batches in flight per worker, each new batch sized from the measured run time so that
    it lasts about :data:`TARGET_BATCH_S` (the per-batch cost of the scheduler, some
    milliseconds, stays a small fraction of the runs' time). Each batch's rows are handed
    to ``sink`` as soon as it finishes.

What can go wrong
    A worker that dies (killed, out of memory) has its batches rerun by the scheduler
    elsewhere; a batch whose worker died ``allowed-failures`` times is split into single
    runs, and a single run that still kills its worker becomes a row with status
    ``crashed``. Rows are values of their key alone, so a rerun gives the same row, and
    the table keeps one per key. An interrupt (KeyboardInterrupt) cancels what is in
    flight and propagates; what the sink has stored stays.
"""
from __future__ import annotations

import contextlib
import logging
import math
import os
import time
from collections import deque
from dataclasses import dataclass, field

from chute_common.errors import UserError

__all__ = ["open_client", "run_tasks", "run_batch", "RunStats", "RunnerError",
           "TARGET_BATCH_S", "worker_count"]

TARGET_BATCH_S = 0.5
IN_FLIGHT_PER_WORKER = 2
MAX_BATCH = 1000


class RunnerError(RuntimeError):
    """The cluster could not run the study (not a fault of one run)."""


class _CancelBeforeStartFilter(logging.Filter):
    """Drops distributed's NameError from ``sync.<locals>.cancel`` (distributed 2026.11).

    A Ctrl-C that lands while ``distributed.utils.sync`` has scheduled its coroutine but
    not yet created its future schedules ``cancel()``, which reads the unassigned
    ``future`` and raises NameError inside tornado's loop; tornado logs it with a
    traceback. Nothing was running, so nothing is lost: the interrupt itself propagates
    as usual. Only that record is dropped.
    """

    def filter(self, record: logging.LogRecord) -> bool:
        exc = record.exc_info[1] if record.exc_info else None
        return not (isinstance(exc, NameError) and "sync.<locals>.cancel" in record.getMessage())


def _quiet_cancel_race() -> None:
    log = logging.getLogger("tornado.application")
    if not any(isinstance(f, _CancelBeforeStartFilter) for f in log.filters):
        log.addFilter(_CancelBeforeStartFilter())


@contextlib.contextmanager
def open_client(workers: int | None = None, scheduler: str | None = None):
    """A ``distributed.Client``: on an embedded local cluster, or on ``scheduler``.

    Parameters
    ----------
    workers : local worker processes (default: one per core).
    scheduler : ``tcp://HOST:PORT`` of a running scheduler (then ``workers`` is unused).
    """
    from distributed import Client, LocalCluster
    _quiet_cancel_race()
    if scheduler is not None:
        if not scheduler.startswith(("tcp://", "tls://")) or ":" not in scheduler[6:]:
            raise UserError(f"--scheduler = {scheduler!r} (must be tcp://HOST:PORT of a "
                            "running Dask scheduler)")
        try:
            client = Client(scheduler, timeout="15s")
        except (OSError, TimeoutError) as exc:
            raise UserError(f"--scheduler {scheduler}: cannot connect "
                            f"({' '.join(str(exc).split())[:200]})") from None
        try:
            _check_workers(client, scheduler)
            yield client
        finally:
            client.close()
        return
    import dask
    n = workers if workers is not None else (os.cpu_count() or 1)
    if n < 1:
        raise UserError(f"--workers = {n} (must be >= 1)")
    # no dashboard, and the HTTP servers every Dask server starts anyway serve nothing
    # and listen on a free loopback port (not 8787, which another program may hold)
    # The worker processes ignore SIGINT (they inherit it from here while they start):
    # Ctrl-C on a terminal reaches the whole process group, and the command, not its
    # workers, decides what an interrupt does. Their logs are kept to CRITICAL: what
    # they log at ERROR is the comm closing under them as the command shuts the cluster
    # down (a heartbeat caught mid-way, with its traceback, after a Ctrl-C); a task's
    # error reaches the command as its exception, a dead worker through the scheduler.
    with dask.config.set({"distributed.scheduler.http.routes": [],
                          "distributed.worker.http.routes": []}), _sigint_ignored():
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                               host="127.0.0.1", scheduler_port=0, dashboard_address=None,
                               worker_dashboard_address=None, silence_logs=logging.CRITICAL,
                               scheduler_kwargs={"dashboard": False,
                                                 "dashboard_address": "127.0.0.1:0"})
    try:
        client = Client(cluster)
        try:
            yield client
        finally:
            client.close()
    finally:
        cluster.close()


@contextlib.contextmanager
def _sigint_ignored():
    import signal
    try:
        old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    except ValueError:                      # not the main thread: nothing to do
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


def _worker_version() -> str:
    from chute_sim import __version__
    return __version__


def _check_workers(client, address: str) -> None:
    """Wait for a worker and check it runs this version of chute."""
    from chute_sim import __version__
    try:
        client.wait_for_workers(1, timeout=30)
    except (TimeoutError, OSError):
        raise UserError(f"--scheduler {address}: no worker joined within 30 s") from None
    versions = client.run(_worker_version)
    other = {w: v for w, v in versions.items() if v != __version__}
    if other:
        w, v = next(iter(other.items()))
        raise UserError(f"--scheduler {address}: worker {w} runs chute {v}, this is "
                        f"chute {__version__} (install the same version on every worker)")


def worker_count(client) -> int:
    return max(1, len(client.scheduler_info(n_workers=-1).get("workers", {})))


def run_batch(plan, keys: list) -> tuple:
    """Run the plan's rows for ``keys`` on a worker: (rows, seconds spent)."""
    start = time.perf_counter()
    rows = [plan.row(k) for k in keys]
    return rows, time.perf_counter() - start


@dataclass
class RunStats:
    """What an engine call did: runs, batches, time on the workers and on the wall."""

    runs: int = 0
    batches: int = 0
    compute_s: float = 0.0
    wall_s: float = 0.0
    workers: int = 0
    crashed: int = 0
    batch_sizes: list = field(default_factory=list)

    def overhead_fraction(self) -> float | None:
        """1 - (worker compute time) / (wall time x workers): the share of the workers'
        time not spent in runs (dispatch, transfer, start-up, idle at the end)."""
        if self.wall_s <= 0.0 or not self.workers:
            return None
        return 1.0 - self.compute_s / (self.wall_s * self.workers)


def run_tasks(client, plan, keys, sink, *, progress=None, batch_size: int | None = None,
              stats: RunStats | None = None) -> RunStats:
    """Run ``plan.row(key)`` for every key on the client's workers.

    Parameters
    ----------
    sink : called with each finished batch's rows (a list of dicts), in completion order.
    progress : called as ``progress(rows)`` after each sink call.
    batch_size : fixed batch size (default: adaptive, see the module docstring).
    stats : a :class:`RunStats` to fill (a new one by default).

    Returns the :class:`RunStats`. KeyboardInterrupt cancels the runs in flight and
    propagates.
    """
    from distributed import as_completed
    from distributed.scheduler import KilledWorker
    stats = stats if stats is not None else RunStats()
    keys = list(keys)
    if not keys:
        return stats
    start = time.perf_counter()
    nworkers = worker_count(client)
    stats.workers = max(stats.workers, nworkers)
    [plan_future] = client.scatter([plan], broadcast=True, hash=False)
    pending = deque(keys)
    singles = deque()                     # keys of a batch that killed its workers
    per_run = [None]                      # measured seconds per run
    share = max(1, math.ceil(len(keys) / (4 * nworkers)))

    def next_size():
        if batch_size is not None:
            return batch_size
        if per_run[0] is None:            # first batches: small, to measure
            return max(1, min(share, 4))
        return max(1, min(MAX_BATCH, share, round(TARGET_BATCH_S / max(per_run[0], 1e-6))))

    ac = as_completed()
    inflight = {}                         # future key -> (future, batch)

    def submit(batch):
        fut = client.submit(run_batch, plan_future, batch, pure=False)
        inflight[fut.key] = (fut, batch)
        ac.add(fut)
        stats.batch_sizes.append(len(batch))

    def fill():
        while len(inflight) < IN_FLIGHT_PER_WORKER * nworkers and (singles or pending):
            if singles:
                submit([singles.popleft()])
            else:
                n = min(next_size(), len(pending))
                submit([pending.popleft() for _ in range(n)])

    try:
        fill()
        for fut in ac:
            _, batch = inflight.pop(fut.key)
            try:
                rows, spent = fut.result()
            except KilledWorker as exc:
                if len(batch) > 1:
                    singles.extend(batch)
                    fill()
                    continue
                rows, spent = [plan.crash_row(batch[0], f"the worker running this run "
                                                        f"died every time it was tried ({exc})")], 0.0
                stats.crashed += 1
            except Exception as exc:          # noqa: BLE001 - the cluster, not a run
                raise RunnerError(f"a batch failed on the cluster: {type(exc).__name__}: "
                                  f"{' '.join(str(exc).split())[:300]}") from exc
            stats.runs += len(rows)
            stats.batches += 1
            stats.compute_s += spent
            if rows and spent > 0.0:
                measured = spent / len(rows)
                per_run[0] = measured if per_run[0] is None else 0.7 * per_run[0] + 0.3 * measured
            sink(rows)
            if progress is not None:
                progress(rows)
            fill()
    except BaseException:
        for fut, _ in list(inflight.values()):
            fut.cancel()
        raise
    finally:
        stats.wall_s += time.perf_counter() - start
        with contextlib.suppress(Exception):
            client.cancel([plan_future])
    return stats
