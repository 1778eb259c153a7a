"""The work of one sweep point: build the system, compute the quantity, return numbers with error bars."""

from __future__ import annotations

import importlib
import importlib.metadata
import platform
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from linkage.sweep.spec import SweepSpec

# Step of a system that has no ``default_dt`` when --dt is not given (time units).
DEFAULT_DT = 0.01

# Packages whose versions are recorded with every point (from the process that computed it).
VERSIONED = ("triple-linkage", "numpy", "scipy", "numba", "mujoco", "dask", "distributed")


def versions() -> dict[str, str]:
    """Versions of Python and of :data:`VERSIONED` in this process (``"absent"`` if not installed)."""
    out = {"python": platform.python_version()}
    for name in VERSIONED:
        try:
            out[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            out[name] = "absent"
    return out


def resolve_factory(text: str) -> Callable[..., Any]:
    """The callable named ``"module:function"``; ``ValueError`` if it cannot be imported."""
    mod_name, _, fn_name = text.partition(":")
    try:
        fn = getattr(importlib.import_module(mod_name), fn_name)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f"factory {text!r} cannot be loaded ({exc}); give 'module:function'") from exc
    if not callable(fn):
        raise ValueError(f"factory {text!r} is not callable")
    return fn


def energy(system: Any, settings: dict[str, Any], seed: int) -> dict[str, Any]:
    """Mean and standard deviation of the kinetic energy W on the attractor (Figs. 7, 12).

    :func:`analysis.stats.energy_statistics` of the orbit from ``system.initial_state(seed)``,
    sampled every ``every`` steps of ``dt`` for ``T`` time units after ``transient``; error bars
    from ``blocks`` batch means. Returns variables ``W_mean``, ``W_mean_err``, ``W_std``,
    ``W_std_err``, ``tau_int`` (integrated autocorrelation time of W) and ``n_samples``.
    """
    from analysis.stats import energy_statistics

    s = energy_statistics(system, dt=settings["dt"], T=settings["T"], every=settings["every"],
                          transient=settings["transient"], nbatch=settings["blocks"], seed=seed)
    return energy_output(s)


def energy_output(s: dict[str, Any]) -> dict[str, Any]:
    """The variables of :func:`energy` from the dict of :func:`analysis.stats.energy_statistics`."""
    data: dict[str, Any] = {k: ((), float(s[k])) for k in ("W_mean", "W_mean_err", "W_std", "W_std_err")}
    data["tau_int"] = ((), float(s["tau_int"]))
    data["n_samples"] = ((), int(s["n"]))
    return {"data": data, "coords": {}}


def lyapunov(system: Any, settings: dict[str, Any], seed: int) -> dict[str, Any]:
    """The physical Lyapunov exponents (Benettin, QR every ``ortho_every`` steps; Figs. 8, 13).

    Error bars: standard error over ``blocks`` consecutive segments of ``T``. Returns variables
    ``lyapunov`` and ``lyapunov_err`` (dimension ``exponent``, largest first), ``lyapunov_sum``
    (the sum of the exponents) and, if the system has ``divergence``, ``mean_divergence``.
    """
    from analysis.lyapunov import lyapunov_spectrum

    res = lyapunov_spectrum(system, dt=settings["dt"], T=settings["T"],
                            transient=settings["transient"], ortho_every=settings["ortho_every"],
                            physical=True, nseg=settings["blocks"], seed=seed)
    if not res.complete:
        raise RuntimeError("the Lyapunov run was interrupted before T")
    exps = np.asarray(res.exponents, dtype=float)
    if not np.all(np.isfinite(exps)):
        raise ValueError("the Lyapunov exponents are not finite; lower --dt")
    data: dict[str, Any] = {
        "lyapunov": (("exponent",), exps),
        "lyapunov_err": (("exponent",), np.asarray(res.stderr, dtype=float)),
        "lyapunov_sum": ((), float(exps.sum())),
    }
    if res.mean_divergence is not None:
        data["mean_divergence"] = ((), float(res.mean_divergence))
    return {"data": data, "coords": {"exponent": (("exponent",), np.arange(1, exps.size + 1))}}


def angles(system: Any, settings: dict[str, Any], seed: int) -> dict[str, Any]:
    """Angle criterion of hyperbolicity (Figs. 5, 9, 14): statistics of the angles ``phi`` between
    the unstable direction and the stable+neutral subspace, ``phi`` near 0 meaning tangencies.

    :func:`analysis.angles.hyperbolicity_angles` over ``T`` with one angle every ``ortho_every``
    steps. Returns ``phi_min``, ``phi_q01`` (1 % quantile) and ``phi_mean`` (radians; the last
    two with batch-means errors over ``blocks``), ``lambda1`` (forward growth rate), ``n_angles``
    and ``angle_density`` (probability density per radian over ``bins`` bins of [0, pi/2],
    coordinate ``angle``).
    """
    from analysis.angles import angle_histogram, hyperbolicity_angles
    from analysis.stats import batch_means

    res = hyperbolicity_angles(system, dt=settings["dt"], T=settings["T"],
                               every=settings["ortho_every"], transient=settings["transient"],
                               physical=True, seed=seed)
    phi = np.asarray(res.phi, dtype=float)
    nb = settings["blocks"]
    q01 = batch_means(phi, nb, lambda a: np.quantile(a, 0.01))
    mean = batch_means(phi, nb, np.mean)
    dens, edges = angle_histogram(phi, settings["bins"])
    data: dict[str, Any] = {
        "phi_min": ((), float(phi.min())),
        "phi_q01": ((), q01.value), "phi_q01_err": ((), q01.stderr),
        "phi_mean": ((), mean.value), "phi_mean_err": ((), mean.stderr),
        "lambda1": ((), float(res.lambda1_forward)),
        "n_angles": ((), int(phi.size)),
        "angle_density": (("angle",), dens),
    }
    return {"data": data, "coords": {"angle": (("angle",), 0.5 * (edges[:-1] + edges[1:]))}}


QUANTITY_FUNCS: dict[str, Callable[..., dict[str, Any]]] = {
    "energy": energy,
    "lyapunov": lyapunov,
    "angles": angles,
}


def _encode(value: Any) -> Any:
    """A number or array as JSON-ready nested lists (floats exact through ``repr``)."""
    a = np.asarray(value)
    if a.dtype.kind in "iub":
        return a.astype(int).tolist()
    return a.astype(float).tolist()


def run_point(spec_dict: dict[str, Any], params: dict[str, float], seed: int) -> dict[str, Any]:
    """Compute the sweep's quantity at one point; the task that every worker runs.

    Parameters: ``spec_dict`` from :meth:`SweepSpec.to_dict`, the point's swept ``params`` and its
    ``seed``. Returns the point record (JSON-serialisable): ``params``, ``seed``, ``data``
    (name -> {"dims", "values"}), ``coords`` (name -> {"dims", "values"}) and ``meta``
    (``wall_s``, ``dt`` used, ``versions``, ``host``). Errors propagate (the runner reports them).
    """
    spec = SweepSpec.from_dict(spec_dict)
    t0 = time.perf_counter()
    system = build_system(spec, params)
    settings = resolved_settings(spec, system)
    out = QUANTITY_FUNCS[spec.quantity](system, settings, seed)
    return make_record(params, seed, out, settings, time.perf_counter() - t0)


def build_system(spec: SweepSpec, params: dict[str, float]) -> Any:
    """The system of the sweep at the point ``params`` (the factory called with fixed + swept)."""
    return resolve_factory(spec.factory)(spec.system, **spec.fixed, **params)


def resolved_settings(spec: SweepSpec, system: Any) -> dict[str, Any]:
    """The spec's settings with ``dt = None`` replaced by the system's ``default_dt``."""
    settings = dict(spec.settings)
    if settings["dt"] is None:
        settings["dt"] = float(getattr(system, "default_dt", DEFAULT_DT))
    return settings


def make_record(params: dict[str, float], seed: int, out: dict[str, Any], settings: dict[str, Any],
                wall_s: float, **meta: Any) -> dict[str, Any]:
    """The JSON-ready point record of a quantity's output ``out`` (see :func:`run_point`)."""
    return {
        "params": dict(params),
        "seed": int(seed),
        "data": {k: {"dims": list(d), "values": _encode(v)} for k, (d, v) in out["data"].items()},
        "coords": {k: {"dims": list(d), "values": _encode(v)} for k, (d, v) in out["coords"].items()},
        "meta": {"wall_s": wall_s, "dt": settings["dt"], "versions": versions(),
                 "host": platform.node(), **meta},
    }
