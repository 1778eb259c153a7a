"""The computations behind the report's figures, each cached by its inputs (orbits, exponents, angles, sweeps)."""

from __future__ import annotations

import dataclasses
import json
import logging
import math
import os
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from linkage.report.cache import ResultCache
from linkage.report.config import Resolution


@dataclasses.dataclass
class Context:
    """What every section needs: the folders, the resolution, the cache, logging and the Dask client.

    out : the report folder. fig_dir : ``out/figures``. data_dir : ``out/data`` (sweep netCDF).
    res : the :class:`Resolution`. cache : the :class:`ResultCache` of ``out/.cache``.
    log : one line of progress (stderr). progress : show the sweeps' progress bars.
    workers / scheduler : where sweeps run (None, None: in-process for quick and tiny, one process
    per core for full). video : render the video. fresh : recompute the sweeps (once each).
    """

    out: Path
    res: Resolution
    cache: ResultCache
    log: Callable[[str], None]
    progress: bool = True
    workers: int | None = None
    scheduler: str | None = None
    video: bool = True
    fresh: bool = False
    #: points of the sweeps computed and reused from ``data/*.nc.parts`` (the page's wall time says so)
    sweep_points: dict = dataclasses.field(default_factory=lambda: {"computed": 0, "reused": 0})
    _client: Any = None
    _refreshed: set = dataclasses.field(default_factory=set)
    _swept: set = dataclasses.field(default_factory=set)
    _cluster: Any = None

    @property
    def fig_dir(self) -> Path:
        """The folder of the figures: ``figures/`` in ``out``."""
        return self.out / "figures"

    @property
    def data_dir(self) -> Path:
        """The folder of the data: ``data/`` in ``out``."""
        return self.out / "data"

    def fig(self, name: str) -> str:
        """Page-relative path of the figure ``name`` (a PNG in ``figures/``)."""
        return f"figures/{name}"

    def client(self):
        """The Dask client of the sweeps (created on first use, closed by :meth:`close`)."""
        if self._client is not None:
            return self._client
        from distributed import Client, LocalCluster

        if self.scheduler is not None:
            self._client = Client(self.scheduler, timeout=30)
        elif self.workers is None and self.res.name != "full":
            # in-process worker thread: the compiled kernels of this process are reused, no
            # second compilation per worker process (the quick report runs on 2 busy cores)
            self._cluster = LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                         dashboard_address=None, silence_logs=logging.CRITICAL)
            self._client = Client(self._cluster)
        else:
            from linkage.sweep.runner import local_cluster

            self._cluster = local_cluster(self.workers)
            self._client = Client(self._cluster)
        return self._client

    def close(self) -> None:
        """Close the Dask client and cluster, if any."""
        for obj in (self._client, self._cluster):
            if obj is not None:
                try:
                    obj.close()
                except Exception:  # closing on the way out: never mask the real error
                    pass
        self._client = self._cluster = None


def make(name: str, params: dict[str, Any]):
    """The system ``name`` with ``params`` (``linkage.registry.make_system``)."""
    from linkage.registry import make_system

    return make_system(name, **params)


def _interrupted(what: str) -> None:
    raise KeyboardInterrupt(f"{what} was interrupted")


def orbit(ctx: Context, task: str, system: str, params: dict[str, Any], *, T: float,
          transient: float, sample_dt: float, dt: float | None = None, seed: int = 0,
          keep: tuple[str, ...] | None = None) -> dict:
    """An orbit of ``system`` sampled every ~``sample_dt`` time units after ``transient``.

    Returns (cached) ``t`` (m,), ``X`` (m, n), ``dt`` (step used), ``every`` and ``obs_<key>``
    (m,) for every observable of the system; with ``keep`` only those of ``X`` and the
    ``obs_<key>`` named there are stored (long runs: the spectra need one observable).
    """
    spec = {"kind": "orbit", "system": system, "params": params, "T": T, "transient": transient,
            "sample_dt": sample_dt, "dt": dt, "seed": seed, "keep": None if keep is None else sorted(keep)}

    def fn() -> dict:
        from analysis.orbit import sample_orbit

        s = make(system, params)
        h = float(dt or s.default_dt)
        every = max(1, round(sample_dt / h))
        t0 = time.perf_counter()
        o = sample_orbit(s, dt=h, T=T, every=every, transient=transient, seed=seed)
        if not o.complete:
            _interrupted(task)
        out = {"t": o.t, "X": o.X, "dt": h, "every": every, "wall_s": time.perf_counter() - t0}
        for k, v in s.observe(o.X, o.t).items():
            out[f"obs_{k}"] = np.asarray(v, dtype=float)
        if keep is not None:
            missing = sorted(set(keep) - set(out))
            if missing:
                raise ValueError(f"{task}: {system} has no {', '.join(missing)} to keep")
            out = {k: v for k, v in out.items() if k in keep or k in ("t", "dt", "every", "wall_s")}
        return out

    return cached(ctx, task, spec, fn)


def lyapunov(ctx: Context, task: str, system: str, params: dict[str, Any], *, T: float,
             transient: float, ortho_time: float, dt: float | None = None, seed: int = 0) -> dict:
    """The physical Lyapunov spectrum: ``exponents``, ``stderr`` (k,), ``T``, ``dt``, ``ortho_every``.

    Also ``tangent_transient``: analysis' default, min(0.05 T, 100), the time before averaging.
    """
    spec = {"kind": "lyapunov", "system": system, "params": params, "T": T, "transient": transient,
            "ortho_time": ortho_time, "dt": dt, "seed": seed}

    def fn() -> dict:
        from analysis.lyapunov import lyapunov_spectrum

        s = make(system, params)
        h = float(dt or s.default_dt)
        k = max(1, round(ortho_time / h))
        nseg = max(2, min(10, int(T / (k * h))))
        r = lyapunov_spectrum(s, dt=h, T=T, transient=transient, ortho_every=k, nseg=nseg,
                              physical=True, seed=seed)
        if not r.complete:
            _interrupted(task)
        return {"exponents": np.asarray(r.exponents), "stderr": np.asarray(r.stderr), "T": r.T,
                "dt": h, "ortho_every": k, "sum": float(np.sum(r.exponents)),
                "tangent_transient": float(r.tangent_transient),
                "mean_divergence": r.mean_divergence, "wall_s": r.wall_s}

    return cached(ctx, task, spec, fn)


def angles(ctx: Context, task: str, system: str, params: dict[str, Any], *, T: float,
           transient: float, interval: float, dt: float | None = None, seed: int = 0,
           align: float | None = None) -> dict:
    """Angles between the unstable and the stable+neutral subspaces: ``phi`` (m,) rad and statistics.

    ``align``: alignment time of the forward vector before the recorded span and of the adjoint
    after it (time units; None: the analysis' default, min(0.1 T, 100), enough for the long runs
    of the reduced systems but not for a short twin run).
    """
    spec = {"kind": "angles", "system": system, "params": params, "T": T, "transient": transient,
            "interval": interval, "dt": dt, "seed": seed}
    if align is not None:
        spec["align"] = align

    def fn() -> dict:
        from analysis.angles import hyperbolicity_angles

        s = make(system, params)
        h = float(dt or s.default_dt)
        every = max(1, round(interval / h))
        r = hyperbolicity_angles(s, dt=h, T=T, every=every, transient=transient, physical=True,
                                 seed=seed, forward_transient=align, backward_transient=align)
        return {"phi": np.asarray(r.phi), **{k: float(v) for k, v in r.stats.items()},
                "lambda1_forward": r.lambda1_forward, "lambda1_adjoint": r.lambda1_adjoint,
                "T": r.T, "dt": h, "every": every, "wall_s": r.wall_s}

    return cached(ctx, task, spec, fn)


def cached(ctx: Context, task: str, spec: dict, fn: Callable[[], dict]) -> dict:
    """The stored result of ``task`` with ``spec``, else ``fn()`` computed (with a line of progress) and stored."""
    hit = ctx.cache.get(task, spec)
    if hit is not None:
        if task not in ctx.cache.misses:  # a result of this run used twice is no hit of an earlier run
            ctx.cache.hits.append(task)
        return hit
    t0 = time.perf_counter()
    ctx.log(f"  {task} ...")
    out = ctx.cache.compute(task, spec, fn)
    ctx.log(f"  {task}: {time.perf_counter() - t0:.1f} s")
    return out


def sweep(ctx: Context, name: str, system: str, quantity: str, mus: tuple[float, ...],
          fixed: dict[str, Any], settings: dict[str, Any]):
    """A sweep over mu with the sweep package (resumable in ``data/NAME.RES.nc.parts``): a Dataset."""
    from linkage.sweep.spec import SweepSpec

    spec = SweepSpec(system, quantity, ("mu",), (tuple(mus),), fixed=dict(fixed),
                     settings=dict(settings), seed=0)
    return run_spec(ctx, name, spec, f"{len(mus)} values of mu")


def run_spec(ctx: Context, name: str, spec, where: str):
    """The sweep ``spec`` as the report runs it (resumable in ``data/NAME.RES.nc.parts``): a Dataset.

    ``where`` says in the log where it runs (e.g. "15 values of mu"). A stored run whose settings
    differ from ``spec`` is recomputed; ``--fresh`` recomputes each sweep once per report run.
    """
    from linkage.sweep.runner import run_sweep
    from linkage.sweep.store import SPEC_FILE, PointStore, parts_dir

    ctx.data_dir.mkdir(parents=True, exist_ok=True)
    out = ctx.data_dir / f"{name}.{ctx.res.name}.nc"
    t0 = time.perf_counter()
    ctx.log(f"  sweep {name}: {spec.quantity} of {spec.system} at {where} ...")
    points = spec.points()
    store = PointStore(parts_dir(out))
    fresh = ctx.fresh and name not in ctx._refreshed
    ctx._refreshed.add(name)
    if not fresh and (store.folder / SPEC_FILE).exists():
        try:
            fresh = json.loads((store.folder / SPEC_FILE).read_text()) != spec.identity()
        except ValueError:
            fresh = True
        if fresh:
            ctx.log(f"  sweep {name}: its settings changed since the stored run; recomputing")
    todo = fresh or len(store.load(points)) < len(points)
    res = run_sweep(spec, out, client=ctx.client() if todo else None, progress=ctx.progress,
                    fresh=fresh, report=lambda m: ctx.log("  " + m))
    if name not in ctx._swept:  # a sweep of this run read again is no reuse of an earlier run
        ctx._swept.add(name)
        ctx.sweep_points["computed"] += len(res.computed)
        ctx.sweep_points["reused"] += len(res.reused)
    ctx.log(f"  sweep {name}: {len(res.computed)} computed, {len(res.reused)} reused, "
            f"{len(res.failed)} failed, {time.perf_counter() - t0:.1f} s")
    ds = res.dataset
    ds.attrs["report_file"] = os.path.relpath(out, ctx.out)
    ds.attrs["report_failed"] = len(res.failed)
    return ds


def ortho_every(dt: float, ortho_time: float) -> int:
    """Steps of ``dt`` per re-orthonormalisation interval ``ortho_time``."""
    return max(1, round(ortho_time / dt))


def default_dt(system: str, params: dict[str, Any]) -> float:
    """The step the system uses by default (its ``default_dt``)."""
    return float(make(system, params).default_dt)


def fmt(x: float | None, err: float | None = None, digits: int = 3) -> str:
    """``x`` with ``digits`` significant digits (and ``± err`` with 2), or ``n/a``."""
    if x is None or not np.isfinite(x):
        return "n/a"
    s = f"{x:.{digits}g}"
    if err is not None and np.isfinite(err) and err > 0:
        s += f" ± {err:.2g}"
    return s


def rms(x: np.ndarray) -> float:
    """Root mean square of ``x``."""
    x = np.asarray(x, dtype=float)
    return float(math.sqrt(np.mean(x * x))) if x.size else float("nan")
