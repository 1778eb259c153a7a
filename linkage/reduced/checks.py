"""Checks of the arguments at the entry points of the systems (the reduced models and the twin).

One place for the checks that the reduced systems (:mod:`linkage.reduced.base`) and the twin
(:mod:`linkage.twin.system`) share, so that both refuse the same inputs with the same words: a
``TypeError`` for a value of the wrong type, a ``ValueError`` for a value out of range, each
naming the argument and saying what is accepted. Lower-level numbers go through
:func:`linkage.geometry._real_scalar` (reals: Python and numpy numbers, never bools) and
:func:`linkage.geometry._check_int` (integers).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from analysis.system import check_step
from linkage.geometry import _check_int, _real_scalar

#: The most steps one call may take: the compiled kernels and MuJoCo count steps in int64, so a
#: larger count would wrap around (and never finish anyway).
MAX_STEPS = 2**63 - 1
#: Range of the kinetic energy W of the conservative flows. The geodesic flow has no time scale
#: (W only rescales time), but the constraint checks are absolute (input_tol, drift_tol): beyond
#: this range the round-off of a correct state exceeds them, or the default step overflows.
W_RANGE = (1e-12, 1e12)


def state_array(x: Any, shapes: tuple[tuple[int, ...], ...], name: str = "x",
                what: str = "") -> np.ndarray:
    """A float64 copy of the array ``x`` with one of the ``shapes``, all entries finite.

    ``TypeError`` when ``x`` is no real array, ``ValueError`` naming ``name``, the accepted shapes
    and ``what`` they are (e.g. the state's entries) when its shape is wrong or an entry is not finite.
    """
    want = " or ".join(str(s) for s in shapes)
    try:
        a = np.array(x, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a real array of shape {want}, got {x!r}") from None
    if a.shape not in shapes:
        raise ValueError(f"{name} must have shape {want}{f' ({what})' if what else ''}, "
                         f"got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite, got {a!r}")
    return a


def state_rows(X: Any, dim: int, name: str = "X") -> np.ndarray:
    """States ``X`` (m, dim) (one state (dim,) becomes (1, dim)) as finite float64; else ``ValueError``."""
    Xa = np.asarray(X, dtype=np.float64)
    if Xa.ndim == 1:
        Xa = Xa[None, :]
    if Xa.ndim != 2 or Xa.shape[1] != dim:
        raise ValueError(f"{name} must have shape (m, {dim}), got shape {np.shape(X)}")
    if not np.all(np.isfinite(Xa)):
        raise ValueError(f"{name} must be finite")
    return Xa


def real(name: str, v: Any, *, lo: float | None = None, strict: bool = False, hi: float | None = None,
         hint: str = "") -> float:
    """``v`` as a finite float, >= ``lo`` (> with ``strict``) and <= ``hi`` where given.

    ``TypeError`` for a non-number (strings, None, bools, sequences), ``ValueError`` otherwise; both
    name ``name``. ``hint`` is appended to the range messages.
    """
    f = _real_scalar(name, v)
    if lo is not None and (f <= lo if strict else f < lo):
        raise ValueError(f"{name} must be {'>' if strict else '>='} {lo:g}, got {f!r}{hint}")
    if hi is not None and f > hi:
        raise ValueError(f"{name} must be <= {hi:g}, got {f!r}{hint}")
    return f


def positive(name: str, v: Any, hint: str = "") -> float:
    """``v`` as a positive finite float (a tolerance, a step); else TypeError/ValueError naming it."""
    return real(name, v, lo=0.0, strict=True, hint=hint)


def integer(name: str, v: Any, *, lo: int = 0) -> int:
    """``v`` as an int >= ``lo`` (Python or numpy integers, not bools or floats)."""
    return _check_int(name, v, lo)


def rng(seed: Any) -> np.random.Generator:
    """The generator of ``initial_state(seed)``: seed None (means 0) or an integer >= 0."""
    if seed is None:
        return np.random.default_rng(0)
    if isinstance(seed, np.random.Generator):
        return seed
    return np.random.default_rng(integer("seed", seed, lo=0))


def kinetic_energy(W: Any) -> float:
    """The kinetic energy W of a conservative flow, within :data:`W_RANGE`."""
    lo, hi = W_RANGE
    w = real("W (kinetic energy)", W, lo=0.0, strict=True)
    if not lo <= w <= hi:
        raise ValueError(f"W (kinetic energy) must be between {lo:g} and {hi:g}, got {w!r}: the "
                         f"flow at W is the flow at W = 0.3 with time scaled by sqrt(W / 0.3), so "
                         f"rescale time instead")
    return w


def step_args(t: Any, dt: Any, nsteps: Any) -> float:
    """The checked arguments of an advance-like call.

    Check the time ``t`` (finite), ``dt`` and ``nsteps`` (:func:`analysis.system.check_step`,
    and at most :data:`MAX_STEPS`) of ``advance``-like calls; returns ``float(t)``.
    """
    if type(t) is not float or t - t != 0.0:  # fast path: a finite float
        t = _real_scalar("t (time)", t)
    check_step(dt, nsteps)
    if nsteps > MAX_STEPS:
        step_total(nsteps)
    return t


def step_total(nsteps: int, per_step: int = 1, dt: Any = None) -> int:
    """The total engine steps of a run, checked.

    ``nsteps * per_step`` (``per_step``: engine timesteps per step of ``dt``, the twin), refused
    above :data:`MAX_STEPS` naming nsteps (and dt).
    """
    total = int(nsteps) * int(per_step)
    if total > MAX_STEPS:
        what = (f"nsteps = {_count(nsteps)}" if per_step == 1 else
                f"dt = {dt!r} and nsteps = {_count(nsteps)} ({_count(per_step)} engine timesteps "
                f"per step)")
        raise ValueError(f"{what} make {_count(total)} steps in one call, more than {MAX_STEPS} "
                         f"(2**63 - 1); lower nsteps (or dt) and split the run into calls")
    return total


def _count(n: int) -> str:
    """A step count for a message (ints too long to print exactly are shown by their size)."""
    n = int(n)
    if n < 10**15:
        return str(n)
    return f"{n:.3g}" if n.bit_length() <= 1000 else f"about 2**{n.bit_length() - 1}"


def tolerance(name: str, v: Any, *, hi: float | None = None, what: str = "") -> float:
    """A positive finite tolerance (``< hi`` where given), named ``name`` (``what``: its meaning)."""
    label = f"{name} ({what})" if what else name
    f = positive(label, v)
    if hi is not None and not f < hi:
        raise ValueError(f"{label} must be in (0, {hi:g}), got {v!r}")
    return f


__all__ = ["MAX_STEPS", "W_RANGE", "integer", "kinetic_energy", "positive", "real", "rng",
           "step_args", "step_total", "tolerance"]
