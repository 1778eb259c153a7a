"""Running a sweep on Dask distributed: a local cluster or an existing one, resumable, with progress."""

from __future__ import annotations

import contextlib
import dataclasses
import logging
import os
import sys
import time
import traceback
import uuid
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from linkage.sweep.spec import Point, SweepSpec
from linkage.sweep.store import PointStore, assemble, check_result_path, parts_dir, write_dataset
from linkage.sweep.tasks import run_point


@dataclasses.dataclass
class SweepOutcome:
    """What a run of a sweep did.

    Attributes: ``out`` (the netCDF file written), ``dataset`` (the assembled ``xarray.Dataset``),
    ``total`` (points in the grid), ``reused`` / ``computed`` (keys of the points found finished /
    computed by this run), ``failed`` (key -> error message with traceback), ``wall_s``.
    """

    out: Path
    dataset: Any
    total: int
    reused: list[str]
    computed: list[str]
    failed: dict[str, str]
    wall_s: float

    @property
    def ok(self) -> bool:
        """True if every point of the grid is in the result."""
        return not self.failed and len(self.reused) + len(self.computed) == self.total


def local_cluster(workers: int | None = None):
    """A ``distributed.LocalCluster`` of ``workers`` processes (default: this machine's cores).

    One thread each, HTTP/dashboard on a free port, quiet logs (failures are reported by
    :func:`run_sweep`).
    """
    from distributed import LocalCluster

    n = (os.cpu_count() or 1) if workers is None else workers
    if not (isinstance(n, int) and n >= 1):
        raise ValueError(f"--workers must be an integer >= 1, got {workers!r}")
    return LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                        dashboard_address=":0", silence_logs=logging.CRITICAL)


@contextlib.contextmanager
def connect(scheduler: str | None = None, workers: int | None = None) -> Iterator[Any]:
    """A Dask ``Client``, closed on exit.

    Of the cluster at ``scheduler`` (``tcp://HOST:8786``) if given, else of a new
    :func:`local_cluster` with ``workers`` processes.
    """
    from distributed import Client

    if scheduler is not None:
        if workers is not None:
            raise ValueError("--workers sizes the local cluster only; with --scheduler the cluster's "
                             "own workers run the points (drop --workers)")
        try:
            client = Client(scheduler, timeout=30)
        except OSError as exc:
            raise ValueError(f"--scheduler {scheduler!r}: cannot connect ({exc}); start one with "
                             "`dask scheduler` and give its tcp://HOST:8786 address") from exc
        with client:
            yield client
        return
    with local_cluster(workers) as cluster, Client(cluster) as client:
        yield client


def _say(msg: str) -> None:
    from tqdm.auto import tqdm

    tqdm.write(msg, file=sys.stderr)


def run_sweep(spec: SweepSpec, out: str | os.PathLike, *, scheduler: str | None = None,
              workers: int | None = None, client: Any = None, fresh: bool = False,
              progress: bool = True, report: Callable[[str], None] | None = None,
              batch: int | None = None, threads: int | None = None,
              steps: float | None = None) -> SweepOutcome:
    """Run every point of ``spec`` that ``out``'s folder of points lacks, then write ``out``.

    Each point is one Dask task (:func:`linkage.sweep.tasks.run_point`); each finished point is
    persisted atomically as it arrives (in ``out + ".parts"``), so a killed run loses only the
    points in flight and the next run of the same sweep computes only the missing ones. A failed
    point is reported through ``report`` (default: a line on stderr) with its parameters and
    the error, recorded, retried by the next run, and leaves the other points alone; the data
    set then holds NaN and ``point_ok = 0`` there. ``client`` (a ``distributed.Client``) is used
    as is; else :func:`connect` (``scheduler`` / ``workers``).

    ``batch = K`` (twin energy sweeps only) makes each task step K twins together with
    ``mujoco.batch`` on ``threads`` threads (default: the cores over the local workers, which
    then default to 1; with ``scheduler``, 0 = all cores of the worker's machine). The records are
    the same as one task per point. ``steps``: the most integration steps of one point, shown in
    the progress bar. A damaged point file is reported through ``report`` and computed again.
    Returns a :class:`SweepOutcome`.
    """
    from tqdm.auto import tqdm

    from linkage.outputs import steps_text

    t0 = time.perf_counter()
    out = check_result_path(out)
    if client is not None and (scheduler is not None or workers is not None):
        raise ValueError("give a client, or scheduler/workers, not both")
    if scheduler is not None and workers is not None:
        raise ValueError("--workers sizes the local cluster only; with --scheduler the cluster's "
                         "own workers run the points (drop --workers)")
    report = report or _say
    if batch is not None:
        from linkage.sweep.batch import check_batchable

        check_batchable(spec)
        if not (isinstance(batch, int) and batch >= 1):
            raise ValueError(f"--batch must be an integer >= 1 (twins per task), got {batch!r}")
        if workers is None and scheduler is None and client is None:
            workers = 1
        if threads is None:
            threads = 0 if (scheduler or client) else max(1, (os.cpu_count() or 1) // workers)
    if threads is not None and not (isinstance(threads, int) and threads >= 0):
        raise ValueError(f"--threads must be an integer >= 0 (0: all cores), got {threads!r}")
    points = spec.points()
    with PointStore(parts_dir(out)) as store:
        store.open(spec, fresh=fresh)
        records = store.load(points, report)
        reused = [p.key for p in points if p.key in records]
        todo = [p for p in points if p.key not in records]
        computed: list[str] = []
        failed: dict[str, str] = {}
        if todo:
            ctx = contextlib.nullcontext(client) if client is not None else connect(scheduler, workers)
            try:
                with ctx as cl, tqdm(total=len(points), initial=len(reused), unit="pt",
                                     file=sys.stderr, desc=f"sweep {spec.quantity}" + (
                                         "" if steps is None else f" ({steps_text(steps)} steps/point)"),
                                     disable=not progress, dynamic_ncols=True, leave=False) as bar:
                    _run_points(cl, spec, todo, store, records, computed, failed, bar, report,
                                batch, threads or 0)
            except KeyboardInterrupt:
                report(f"sweep: interrupted; {len(records)} of {len(points)} points are kept in "
                       f"{store.folder}; run the same command again to compute the rest")
                raise
        ds = assemble(spec, records, failed)
        write_dataset(ds, out)
    return SweepOutcome(out, ds, len(points), reused, computed, failed, time.perf_counter() - t0)


def _run_points(client: Any, spec: SweepSpec, todo: list[Point], store: PointStore,
                records: dict[str, Any], computed: list[str], failed: dict[str, str],
                bar: Any, report: Callable[[str], None], batch: int | None = None,
                threads: int = 0) -> None:
    """Submit ``todo`` (one task per point, or per ``batch`` points) and collect the results.

    Each result is persisted as it completes; each failure is recorded and reported.
    """
    from distributed import as_completed

    if not client.scheduler_info().get("workers"):
        report(f"sweep: no workers at {client.scheduler.address} yet; waiting for `dask worker` to join")
    spec_dict = spec.to_dict()
    token = uuid.uuid4().hex[:8]
    futures: dict[Any, list[Point]] = {}
    if batch:
        from linkage.sweep.batch import run_batch

        for i in range(0, len(todo), batch):
            chunk = todo[i : i + batch]
            fut = client.submit(run_batch, spec_dict, [(p.params, p.seed) for p in chunk], threads,
                                key=f"sweep-batch-{token}-{i}", pure=False, retries=0)
            futures[fut] = chunk
    else:
        for i, p in enumerate(todo):
            fut = client.submit(run_point, spec_dict, p.params, p.seed,
                                key=f"sweep-point-{token}-{i}", pure=False, retries=0)
            futures[fut] = [p]

    def fail(p: Point, msg: str, detail: str) -> None:
        failed[p.key] = f"{msg}\n{detail}"
        store.save_failure(p, failed[p.key])
        report(f"sweep: point {p.key} (seed {p.seed}) failed: {msg}")

    try:
        for fut in as_completed(list(futures)):
            pts = futures.pop(fut)
            try:
                res = fut.result()
            except Exception as exc:
                tb = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))
                results = [{"error": f"{type(exc).__name__}: {exc}", "detail": tb}] * len(pts)
            else:
                results = res if batch else [{"record": res}]
            for p, r in zip(pts, results):
                if "record" in r:
                    store.save(p, r["record"])
                    records[p.key] = r["record"]
                    computed.append(p.key)
                else:
                    fail(p, r["error"], r.get("detail", ""))
                bar.update(1)
            fut.release()
    except BaseException:
        client.cancel(list(futures))
        raise
