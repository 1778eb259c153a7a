"""One system's compiled kernels from its field and constraint: RK4 loops, DOP853, constraint values, cached entry points."""

from __future__ import annotations

import hashlib
import inspect
import types
from pathlib import Path
from typing import Any, NamedTuple

import numba

from linkage.reduced.dop853 import TABLES, make_dop853
from linkage.reduced.dop853_tangent import make_dop853_tangent
from linkage.reduced.layout import BADINPUT, DRIFT, MAXSTEPS, NONFINITE, OFFSURFACE, OK
from linkage.reduced.projection import FREE, MAXIT, TOL_POS, Constraint
from linkage.reduced.rk4 import NUMPY, make_loops

__all__ = ["BADINPUT", "DRIFT", "MAXIT", "MAXSTEPS", "NONFINITE", "OFFSURFACE", "OK", "TABLES", "TOL_POS",
           "Kernels", "build"]


class Kernels(NamedTuple):
    """The compiled kernels of one system (``build``); every one checks its input state itself.

    Entry (every kernel): a non-finite x0 (or V0) -> BADINPUT; in the projecting modes a residual
    above itol -> OFFSURFACE, else x0 is projected; unprojected modes check it against tol
    (MODE_RAISE).

    - ``trajectory(x0, t0, dt, nsamples, every, p, mode, tol, itol)`` -> (X (nsamples, n), status,
      maxres, rows)
    - ``tangent(x0, t0, dt, nsteps, nint, V0 (n, k), p, mode, tol, itol, phys)`` -> (x, V,
      R (nint, k, k), div (nint,), status, maxres, done): the exact Jacobian of the RK4 step; in
      MODE_PROJECT followed by the linearised projection (and V0 first mapped by the linearised
      projection at x0); MODE_PROJECT_STATE projects the state only. nint >= 1: nint intervals of
      nsteps, each followed (phys = 1: after the orthogonal projection onto the physical tangent
      space) by QR, V <- Q, with the triangle in R and the divergence at the interval's end in div.
    - ``tangent8``: the same as ``tangent`` with the fixed-step 8th-order DOP853 step
      (:mod:`linkage.reduced.dop853_tangent`) instead of RK4
    - ``field_jacobian(t, x, p)`` -> (f (n,), J (n, n))
    - ``dop853(x0, t0, t_out, p, mode, tol, rtol, atol, h0, max_steps, A, B, C, E3, E5)`` -> (X (m, n),
      status, maxres, accepted, rejected, rows)
    - constrained systems: ``constraint_values(X (m, 6), p)`` -> (C, C_dot, grad C (m, 3),
      Hess C (m, 3, 3), Lambda (m,)) and ``project(x0, p)`` -> (x, evaluations; > MAXIT: failed).
    """

    trajectory: Any
    tangent: Any
    field_jacobian: Any
    dop853: Any
    constraint_values: Any
    project: Any
    constrained: bool
    autonomous: bool
    dim: int = 6
    tangent8: Any = None


# Cached entry points. numba caches a function by its file, qualname and bytecode, and the closures
# of a factory only by a random id of their compiled callees (so never across processes). Each
# entry point is therefore a function without a closure, made from one of the templates below under
# a name unique to the system, whose global ``_IMPL`` is the system's compiled closure: compiled on
# first use, then loaded from numba's cache. linkage/reduced/cache.py drops the cache when a source
# of the package changes; a field defined outside the package puts the hash of its module's source
# into the names instead, so that an edited field is compiled afresh.


def _trajectory(x0, t0, dt, nsamples, every, p, mode, tol, itol):
    return _IMPL(x0, t0, dt, nsamples, every, p, mode, tol, itol)  # noqa: F821


def _tangent(x0, t0, dt, nsteps, nint, V0, p, mode, tol, itol, phys):
    return _IMPL(x0, t0, dt, nsteps, nint, V0, p, mode, tol, itol, phys)  # noqa: F821


def _tangent8(x0, t0, dt, nsteps, nint, V0, p, mode, tol, itol, phys):
    return _IMPL(x0, t0, dt, nsteps, nint, V0, p, mode, tol, itol, phys)  # noqa: F821


def _field_jacobian(t, x, p):
    return _IMPL(t, x, p)  # noqa: F821


def _dop853(x0, t0, t_out, p, mode, tol, rtol, atol, h0, max_steps, A, B, C, E3, E5):
    return _IMPL(x0, t0, t_out, p, mode, tol, rtol, atol, h0, max_steps, A, B, C, E3, E5)  # noqa: F821


def _constraint_values(X, p):
    return _IMPL(X, p)  # noqa: F821


#: The labels of the kernel sets built in this process (each names compiled code: unique).
_LABELS: set[str] = set()


_PACKAGE = Path(__file__).resolve().parent


def _source_tag(*functions) -> str:
    """``""`` for fields of this package, else ``_`` and a hash of the source files defining them."""
    files = sorted({Path(inspect.getsourcefile(getattr(f, "py_func", f))).resolve() for f in functions})
    outside = [f for f in files if f.parent != _PACKAGE]
    if not outside:
        return ""
    h = hashlib.sha1()
    for f in outside:
        h.update(f.read_bytes())
    return "_" + h.hexdigest()[:12]


def _entry(template, label: str, impl, cache: bool):
    """The compiled entry point ``{label}{template name}`` calling ``impl``, cached on disk if ``cache``."""
    name = f"{label}{template.__name__}"
    fn = types.FunctionType(template.__code__, {"_IMPL": impl, "__name__": __name__}, name)
    fn.__qualname__ = name
    return numba.njit(cache=cache, error_model=NUMPY)(fn)


def build(label: str, field, field_jac, constraint: Constraint = FREE, *, multiplier=None, trig: bool = True,
          carrier: bool = False, cache: bool = True, dim: int = 6) -> Kernels:
    """The kernels of one system, compiled lazily on first use.

    ``label``: a Python identifier unique to the kernel set (it names the compiled code and the
    cache files); ``field(x, sn, cs, sO, cO, p, out, g, H, th)`` and ``field_jac(x, sn, cs, sO, cO,
    p, out, J, D, g, H, th, g2, H2)``: the vector field and its analytic Jacobian (numba functions,
    see :mod:`linkage.reduced.rk4`); ``constraint``: ``projection.SCHWARZ``, ``projection.CLOSURE``
    or ``FREE``; ``multiplier``: the constrained field's Lagrange multiplier (the constraint's
    signature); ``trig``: the field reads sin, cos of the angles; ``carrier``: it reads sin, cos of
    Omega t (not autonomous); ``cache``: keep the compiled code on disk (numba's cache; for a field
    outside this package the names carry a hash of its module's source); ``dim``: the state
    dimension (6 for the linkage models, 7 for the circuits).
    """
    if not label.isidentifier():
        raise ValueError(f"kernel label must be a Python identifier, got {label!r}")
    if label in _LABELS:
        raise ValueError(f"kernel label {label!r} is taken (it names the compiled code); choose another")
    _LABELS.add(label)
    if constraint.constrained and multiplier is None:
        raise TypeError(f"{label}: a constrained system needs its multiplier")
    traj, tan, fj = make_loops(label, field, field_jac, constraint, trig=trig, carrier_on=carrier, dim=dim)
    dop = make_dop853(label, field, constraint)
    tan8 = make_dop853_tangent(label, field_jac, constraint, carrier_on=carrier, dim=dim)
    name = label + _source_tag(field, field_jac, *([multiplier] if multiplier is not None else []))
    values = project = None
    if constraint.constrained:
        values = _entry(_constraint_values, name, constraint.values(label, multiplier), cache)
        project = constraint.project
    return Kernels(_entry(_trajectory, name, traj, cache), _entry(_tangent, name, tan, cache),
                   _entry(_field_jacobian, name, fj, cache), _entry(_dop853, name, dop, cache),
                   values, project, constraint.constrained, not carrier, int(dim),
                   _entry(_tangent8, name, tan8, cache))
