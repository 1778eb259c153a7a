"""The parameter sets of a comparison study in parallel: one process per set, sharing the part cache on disk.

:func:`run_cases` runs :func:`linkage.compare.study.run_case` for several parameter sets at once in
``workers`` processes (``spawn``: nothing of the parent's engine or threads is inherited). Each
process opens the same :class:`linkage.compare.cache.PartCache` folder; every part's key holds its
parameter set, so two processes never write the same file, and a part is moved into place whole
(``os.replace``), so an interrupted run keeps every finished part and the next run computes only
the rest. The engine's runs inside one set stay serial (the twin is one thread), so the speed-up is
at most the number of sets, less when one set (the one with the softness sweep) dominates.
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import os
from pathlib import Path
from typing import Any

#: Environment of the worker processes: one thread each for the BLAS and numba (the processes are
#: the parallelism; more threads per process would oversubscribe the cores).
WORKER_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
              "NUMBA_NUM_THREADS": "1"}


def check_workers(workers: Any) -> int:
    """``workers`` as an int >= 1, else ``ValueError`` saying what to pass."""
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers must be an integer >= 1 (processes, one parameter set each), got {workers!r}")
    return workers


def _one(torque: str, mu: float, nu: float, preset: Any, cache_dir: str | None, parts: tuple[str, ...]
         ) -> tuple[dict[str, Any], int, int]:
    """Run one parameter set in a worker: (raw results, cache hits, cache misses)."""
    from linkage.compare.cache import PartCache
    from linkage.compare.study import run_case

    cache = PartCache(cache_dir)
    raw = run_case(torque, mu, nu, preset=preset, cache=cache, parts=parts)
    return raw, cache.hits, cache.misses


def run_cases(jobs: list[tuple[str, float, float, tuple[str, ...]]], preset: Any,
              cache_dir: str | os.PathLike | list[str | os.PathLike | None] | None, workers: int,
              bar: Any = None) -> tuple[list[dict[str, Any]], int, int]:
    """Run ``jobs`` (torque, mu, nu, parts) in ``workers`` processes; (raw results in job order, hits, misses).

    ``cache_dir``: one folder for every job, or a list with one per job; None: that job's process
    keeps its parts in memory only. ``bar`` (tqdm-like) counts finished parameter sets. The
    longest job is started first. Ctrl-C stops the workers; the parts they finished are in the cache.
    """
    workers = check_workers(workers)
    dirs = list(cache_dir) if isinstance(cache_dir, (list, tuple)) else [cache_dir] * len(jobs)
    if len(dirs) != len(jobs):
        raise ValueError(f"cache_dir names {len(dirs)} folders for {len(jobs)} jobs; give one, or one per job")
    folders = [None if d is None else str(Path(d)) for d in dirs]
    if bar is not None and hasattr(bar, "total"):
        bar.total = (bar.total or 0) + len(jobs)
    # the sets with the softness sweep take the longest: start them first
    order = sorted(range(len(jobs)), key=lambda i: "softness" not in jobs[i][3])
    saved = {k: os.environ.get(k) for k in WORKER_ENV}
    os.environ.update(WORKER_ENV)  # inherited by the spawned workers
    out: list[dict[str, Any] | None] = [None] * len(jobs)
    hits = misses = 0
    pool = cf.ProcessPoolExecutor(max_workers=min(workers, len(jobs)),
                                  mp_context=multiprocessing.get_context("spawn"))
    try:
        futs = {pool.submit(_one, *jobs[i][:3], preset, folders[i], tuple(jobs[i][3])): i for i in order}
        for fut in cf.as_completed(futs):
            i = futs[fut]
            raw, h, m = fut.result()
            out[i], hits, misses = raw, hits + h, misses + m
            if bar is not None:
                torque, mu = jobs[i][:2]
                bar.set_description(f"compare: {torque} mu={mu:g} done"[:60])
                bar.update(1)
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    pool.shutdown(wait=True)
    return [r for r in out if r is not None], hits, misses
