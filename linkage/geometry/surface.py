"""Points and velocities on the closure surface: theta (3,) radians, omega (3,) rad/time; the Schwarz surface sum cos theta = 0."""

from __future__ import annotations

import math

import numpy as np

from linkage.geometry.circumcircle import (
    CENTRES,
    TWO_PI,
    _full,
    _pins,
    closure,
    closure_derivs_into_nb,
)
from linkage.geometry.lengths import (
    _check_finite_out,
    _check_int,
    _check_theta1,
    check_assembly,
    check_lengths,
)
from linkage.geometry.placement import _GRAD_SINGULAR, _singular_message, place

# --------------------------------------------------------------------------- velocities


def project_velocity(theta, omega, r, R) -> np.ndarray:
    """Projection (3,) of the angular velocity omega (3,) rad/time onto the tangent plane at theta.

    The tangent plane is grad F . omega = 0 at theta (3,). Raises ``ValueError`` at a singular
    theta (grad F = 0).
    """
    t = _check_theta1(theta)
    w = _check_theta1(omega, name="omega")
    rv, Rv = check_lengths(r, R)
    g = np.empty(3)
    H = np.empty((3, 3))
    F = closure_derivs_into_nb(t, rv, Rv, g, H)
    gg = float(g @ g)
    if not (math.isfinite(F) and gg >= (_GRAD_SINGULAR * rv) ** 2):
        raise ValueError(_singular_message(t, rv, Rv, f"|grad F| = {math.sqrt(gg):.3g}, the tangent "
                                           f"plane is undefined"))
    with np.errstate(over="ignore", invalid="ignore"):
        out = w - (g @ w / gg) * g
    return _check_finite_out(out, f"omega = {np.array2string(w, precision=3)}")


def placement_rates(theta, omega, r, R) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rates of a moving closed linkage: (omega_t (3,), rod_rates (3,), P0_dot (2,)).

    omega_t = :func:`project_velocity` of omega; P0_dot = sum_j dO/dtheta_j omega_t_j (exact
    derivative of the circumcentre); rod_rates = d/dt of :class:`Placement` ``rod_angles``
    (rad/time) = cross(P0 - P_k, d/dt (P0 - P_k)) / |P0 - P_k|^2. theta should be on F = 0
    (use :func:`place` first); rates are per unit of the time unit of omega.
    """
    t = _check_theta1(theta)
    wt = project_velocity(t, omega, r, R)
    rv, _Rv = check_lengths(r, R)
    _rho, _g, _H, Oc, dO, _d = _full(t, rv)
    P = _pins(t, rv)
    c = CENTRES[:, 0] + 1j * CENTRES[:, 1]
    q = r * c * np.exp(1j * t)
    dP = np.stack([q.imag, -q.real], axis=-1)  # dP_k/dtheta_k = -i q_k
    dv = Oc[None, :] - P  # rods, pin -> hinge
    with np.errstate(over="ignore", invalid="ignore"):
        P0_dot = wt @ dO
        dv_dot = P0_dot[None, :] - dP * wt[:, None]
        rod_rates = (dv[:, 0] * dv_dot[:, 1] - dv[:, 1] * dv_dot[:, 0]) / np.einsum("kd,kd->k", dv, dv)
    what = f"omega = {np.array2string(np.asarray(omega, dtype=float), precision=3)}"
    return wt, _check_finite_out(rod_rates, what), _check_finite_out(P0_dot, what)


# --------------------------------------------------------------------------- surface points


def surface_point(seed_or_rng, r, R) -> np.ndarray:
    """A point theta (3,) (radians, in (-pi, pi]) of the closure surface F = 0, deterministic in the seed.

    Draws theta uniformly on the torus and places it with :func:`place` (so the distribution on the
    surface is not the area measure); ``seed_or_rng`` is an int seed or a ``numpy.random.Generator``.
    """
    rv, Rv = check_assembly(r, R)
    if isinstance(seed_or_rng, np.random.Generator):
        rng = seed_or_rng
    elif isinstance(seed_or_rng, (int, np.integer)) and not isinstance(seed_or_rng, bool):
        rng = np.random.default_rng(_check_int("seed_or_rng (seed)", seed_or_rng))
    else:
        raise TypeError(f"seed_or_rng must be an int seed or a numpy Generator, got {seed_or_rng!r}")
    for _ in range(20):
        t0 = rng.uniform(-math.pi, math.pi, 3)
        try:
            t = place(t0, rv, Rv).theta
        except ValueError:
            continue
        return place(np.mod(t + math.pi, TWO_PI) - math.pi, rv, Rv).theta
    return _canonical_point(rv, Rv)


def _canonical_point(r: float, R: float) -> np.ndarray:
    """A regular surface point for every assemblable (r, R), without a random start.

    For R <= 1 + r: the diagonal theta = (phi, phi, phi) (the pin triangle stays equilateral, of
    circumradius |1 - r e^{i phi}|). Else (r > 1/2): the symmetric path theta = (-b, 0, b), on which
    the circumradius climbs from 1 - r to R_max (or to infinity for r >= 3/4); bisection in b.
    """
    if R <= 1.0 + r:
        phi = math.acos(min(1.0, max(-1.0, (1.0 + r * r - R * R) / (2.0 * r))))
        return place(np.full(3, phi), r, R).theta
    bs = np.linspace(0.0, math.pi, 2001)
    F = closure(np.stack([-bs, np.zeros_like(bs), bs], axis=-1), r, R)
    ok = np.isfinite(F)
    idx = np.flatnonzero(ok[:-1] & ok[1:] & (np.sign(F[:-1]) != np.sign(F[1:])))
    if idx.size == 0:  # pragma: no cover - excluded by check_assembly
        raise ValueError(f"no regular point of the closure surface found at r = {r!r}, R = {R!r}")
    lo, hi = float(bs[idx[0]]), float(bs[idx[0] + 1])
    flo = float(F[idx[0]])
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        fm = closure(np.array([-mid, 0.0, mid]), r, R)
        if (fm < 0) == (flo < 0):
            lo, flo = mid, fm
        else:
            hi = mid
    return place(np.array([-lo, 0.0, lo]), r, R).theta


# --------------------------------------------------------------------------- the Schwarz surface (r -> 0)
# (linkage.reduced.systems still has copies of these two; it is to import them from here.)


def schwarz_point(rng: np.random.Generator) -> np.ndarray:
    """Angles (3,) on sum cos theta = 0, uniform in theta1, theta2 (|cos1 + cos2| <= 0.95)."""
    while True:
        t1, t2 = rng.uniform(0.0, 2.0 * math.pi, 2)
        s = -(math.cos(t1) + math.cos(t2))
        if abs(s) <= 0.95:
            t3 = math.acos(s)
            if rng.random() < 0.5:
                t3 = 2.0 * math.pi - t3
            return np.array([t1, t2, t3])


def tangent_velocity(rng: np.random.Generator, grad: np.ndarray, speed: float) -> np.ndarray:
    """A random velocity (3,) orthogonal to grad, of norm speed."""
    v = rng.normal(size=3)
    v -= (v @ grad) / (grad @ grad) * grad
    return v * (speed / np.linalg.norm(v))
