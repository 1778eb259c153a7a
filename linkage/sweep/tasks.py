"""The work of one sweep point: build the system, compute the quantity, return numbers with error bars."""

from __future__ import annotations

import importlib
import importlib.metadata
import itertools
import math
import platform
import sys
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from linkage.outputs import VERSIONED, versions  # noqa: F401  (recorded in every point)
from linkage.sweep.spec import SweepSpec

# Step of a system that has no ``default_dt`` when --dt is not given (time units).
DEFAULT_DT = 0.01

#: Most integration steps one point may take (a guard for callers of the API, far above what a
#: point can finish: the ``linkage sweep`` command refuses points beyond its ``--max-steps``).
MAX_POINT_STEPS = 1e15

# Packages whose versions are recorded with every point (from the process that computed it).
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
    """Angle criterion of hyperbolicity (Figs. 5, 9, 14): statistics of the angles ``phi``.

    ``phi`` is the angle between the unstable direction and the stable+neutral subspace, ``phi``
    near 0 meaning tangencies.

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


def step_plan(quantity: str, settings: dict[str, Any]) -> list[tuple[str, float, float]]:
    """What a point integrates, as ``(option, time, factor)``: ``factor * time / dt`` steps each.

    energy: the transient and T; lyapunov: the transient, the tangent transient
    (``min(0.05 T, 100)``) and T; angles: the transient once and the forward transient, T and the
    backward transient (``min(0.1 T, 100)`` each) twice (forward pass, then recomputed backwards).
    """
    T, tr = float(settings["T"]), float(settings["transient"])
    if quantity == "energy":
        return [("--transient", tr, 1.0), ("--T", T, 1.0)]
    if quantity == "lyapunov":
        return [("--transient", tr, 1.0), ("tangent-transient", min(0.05 * T, 100.0), 1.0),
                ("--T", T, 1.0)]
    if quantity == "angles":
        a = min(0.1 * T, 100.0)
        return [("--transient", tr, 1.0), ("forward-transient", a, 2.0), ("--T", T, 2.0),
                ("backward-transient", a, 2.0)]
    raise ValueError(f"unknown quantity {quantity!r}")


def point_steps(quantity: str, settings: dict[str, Any], system: Any = None) -> float:
    """Integration steps of one point (engine steps for a system with a smaller ``timestep``)."""
    h = float(settings["dt"])
    engine = getattr(system, "timestep", None)
    if engine is not None and engine < h:
        h = float(engine)
    return sum(f * t / h for _o, t, f in step_plan(quantity, settings))


def check_point_settings(quantity: str, settings: dict[str, Any], system: Any = None) -> None:
    """Raise ``ValueError`` (naming the option) unless a point with ``settings`` can run.

    ``settings`` has dt resolved. A point can run with enough samples or intervals for the
    ``blocks`` error bars, and at most :data:`MAX_POINT_STEPS` steps; the quantities lyapunov and
    angles need a system with a tangent map (not the electronic twin: ``has_tangent`` False).
    """
    if quantity != "energy" and getattr(system, "has_tangent", True) is False:
        raise ValueError(f"--quantity {quantity} needs the tangent map, which {getattr(system, 'name', 'this system')} "
                         "does not have (ngspice gives no derivatives); sweep --quantity energy, or take its "
                         "largest exponent from nearby runs (linkage lyapunov)")
    dt, T, nb = float(settings["dt"]), float(settings["T"]), int(settings["blocks"])
    if quantity == "energy":
        tau = dt * settings["every"]
        n = math.floor(T / tau + 1e-9) + 1
        if n < nb:
            raise ValueError(f"--T {T:g} records {n} sample(s) of W (one per dt {dt:g} x --every "
                             f"{settings['every']}), fewer than --blocks {nb}; lengthen --T or lower "
                             "--every/--dt/--blocks")
    else:
        tau = dt * settings["ortho_every"]
        n = round(T / tau) if quantity == "angles" else round(T / (nb * tau)) * nb
        if n < nb:
            raise ValueError(f"--T {T:g} holds {n} interval(s) of dt {dt:g} x --ortho-every "
                             f"{settings['ortho_every']}, fewer than --blocks {nb}; lengthen --T or "
                             "lower --ortho-every/--dt/--blocks")
    steps = point_steps(quantity, settings, system)
    if not steps <= MAX_POINT_STEPS:
        raise ValueError(f"the point would take {steps:.3g} steps of dt {dt:g} (--T {T:g}, --transient "
                         f"{settings['transient']:g}), more than {MAX_POINT_STEPS:.0e}: it would never "
                         "finish; shorten --T/--transient or raise --dt")


def corner_points(spec: SweepSpec) -> list[dict[str, float]]:
    """The grid's corners: every combination of the extreme values of the swept parameters.

    The smallest and largest value of each swept parameter (one to four points), where a step that
    the parameters set is smallest or largest.
    """
    ends = [sorted({vs[0], vs[-1]}) for vs in spec.values]
    return [dict(zip(spec.params, combo)) for combo in itertools.product(*ends)]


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
    quiet_engine()
    settings = resolved_settings(spec, system)
    check_point_settings(spec.quantity, settings, system)
    out = QUANTITY_FUNCS[spec.quantity](system, settings, seed)
    return make_record(params, seed, out, settings, time.perf_counter() - t0)


def quiet_engine() -> None:
    """If MuJoCo is loaded, keep its warnings out of ``MUJOCO_LOG.TXT`` and the worker's console.

    The twin checks the engine's warning counters and raises a clear error itself.
    """
    if "mujoco" in sys.modules:
        from linkage.twin.mjlog import capture_mujoco_warnings

        capture_mujoco_warnings()


def build_system(spec: SweepSpec, params: dict[str, float]) -> Any:
    """The system of the sweep at the point ``params`` (the factory called with fixed + swept)."""
    return resolve_factory(spec.factory)(spec.system, **spec.fixed, **params)


def resolved_settings(spec: SweepSpec, system: Any) -> dict[str, Any]:
    """The spec's settings with ``dt = None`` and ``ortho_every = None`` resolved for ``system``.

    ``dt = None`` is replaced by the system's ``default_dt`` and ``ortho_every = None`` by
    :func:`default_ortho_every` (the system's QR interval in time).
    """
    settings = dict(spec.settings)
    if settings["dt"] is None:
        settings["dt"] = float(getattr(system, "default_dt", DEFAULT_DT))
    if "ortho_every" in settings and settings["ortho_every"] is None:
        settings["ortho_every"] = default_ortho_every(system, settings["dt"])
    return settings


def default_ortho_every(system: Any, dt: float) -> int:
    """Default steps of ``dt`` between QR re-orthonormalisations, as ``linkage lyapunov`` chooses.

    10, or more where the system sets a shortest QR interval in time (``ortho_time``; the twin's
    0.1 = 100 engine steps).
    """
    return max(10, round(float(getattr(system, "ortho_time", 0.0)) / float(dt)))


def make_record(params: dict[str, float], seed: int, out: dict[str, Any], settings: dict[str, Any],
                wall_s: float, **meta: Any) -> dict[str, Any]:
    """The JSON-ready point record of a quantity's output ``out`` (see :func:`run_point`)."""
    return {
        "params": dict(params),
        "seed": int(seed),
        "data": {k: {"dims": list(d), "values": _encode(v)} for k, (d, v) in out["data"].items()},
        "coords": {k: {"dims": list(d), "values": _encode(v)} for k, (d, v) in out["coords"].items()},
        "meta": {"wall_s": wall_s, "dt": settings["dt"], "ortho_every": settings.get("ortho_every"),
                 "versions": versions(),
                 "host": platform.node(), **meta},
    }
