"""Periodic orbits by Newton shooting and their Floquet multipliers and exponents."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence

import numpy as np

from analysis.system import System, check_state, check_system
from analysis.tangent import TangentMap, check_duration


def wrap_difference(d: np.ndarray, wrap: Sequence[int], period: float = 2 * math.pi) -> np.ndarray:
    """``d`` with the components ``wrap`` (angle coordinates) reduced to ``[-period/2, period/2)``."""
    d = np.array(d, dtype=float, copy=True)
    if len(wrap):
        w = list(wrap)
        d[..., w] = (d[..., w] + period / 2) % period - period / 2
    return d


@dataclasses.dataclass
class PeriodicOrbit:
    """A periodic orbit: ``advance(x0, t0, T/nsteps, nsteps) = x0`` modulo ``period`` in the ``wrap`` coordinates.

    Attributes
    ----------
    x0 : (n,) a point of the orbit. T : period (time units). nsteps : integration steps per period.
    t0 : start time (matters for non-autonomous systems). residual : max-norm of the wrapped
    mismatch after one period. iterations : Newton iterations used. converged : residual <= tol.
    wrap, period : the angle coordinates and their period.
    """

    x0: np.ndarray
    T: float
    nsteps: int
    t0: float
    residual: float
    iterations: int
    converged: bool
    wrap: tuple[int, ...]
    period: float

    @property
    def dt(self) -> float:
        """Step of the orbit's discretisation (time units)."""
        return self.T / self.nsteps

    def sample(self, system: System, nsamples: int = 200) -> np.ndarray:
        """``nsamples`` states along one period, shape ``(nsamples, n)`` (``nsteps`` a multiple helps)."""
        every = max(1, self.nsteps // nsamples)
        X = np.empty((nsamples, system.dim))
        x = self.x0.copy()
        t = self.t0
        for i in range(nsamples):
            X[i] = x
            x = np.asarray(system.advance(x, t, self.dt, every), dtype=float)
            t += every * self.dt
        return X


def _flow(system: System, x: np.ndarray, t0: float, T: float, N: int) -> np.ndarray:
    return np.asarray(system.advance(x, t0, T / N, N), dtype=float)


def periodic_orbit(
    system: System,
    x0: np.ndarray,
    T: float,
    *,
    dt: float | None = None,
    nsteps: int | None = None,
    wrap: Sequence[int] = (),
    period: float = 2 * math.pi,
    t0: float = 0.0,
    tol: float = 1e-10,
    maxiter: int = 40,
) -> PeriodicOrbit:
    """Refine a guess ``(x0, T)`` of a periodic orbit by Newton's method on the shooting map.

    For an autonomous system the unknowns are ``x0`` and ``T``, with the phase condition
    ``g . dx = 0`` (``g = d phi_T / dT``, the flow direction at the orbit), so the
    ``(n+1) x (n+1)`` system ``[[M - I, g], [g^T, 0]] [dx; dT] = [-r; 0]`` is solved by least squares
    (constrained systems make ``M - I`` singular off their manifold). A non-autonomous system's
    ``T`` is its forcing period and is kept fixed. The period is integrated with
    ``nsteps = round(T / dt)`` fixed steps (or ``nsteps`` given), ``dt = T / nsteps`` following T.

    Parameters
    ----------
    wrap : indices of angle coordinates, compared modulo ``period`` (a rotation returns to its
        start shifted by 2 pi). tol : max-norm of the wrapped mismatch to stop at.
    Raises ``ValueError`` for bad input; returns ``converged=False`` if Newton did not reach ``tol``.
    """
    system = check_system(system)
    x = check_state(system, x0, None)
    T = check_duration("T", T, positive=True)
    if nsteps is None:
        if dt is None:
            raise ValueError("give dt (target step, time units) or nsteps (steps per period)")
        dt = check_duration("dt", dt, positive=True)
        nsteps = max(1, round(T / dt))
    if not (isinstance(nsteps, (int, np.integer)) and nsteps >= 1):
        raise ValueError(f"nsteps must be a positive int, got {nsteps!r}")
    wrap = tuple(int(i) for i in wrap)
    if any(not 0 <= i < system.dim for i in wrap):
        raise ValueError(f"wrap indices must lie in 0..{system.dim - 1}, got {wrap!r}")
    N = int(nsteps)
    n = system.dim
    auto = bool(system.autonomous)
    res = math.inf
    it = 0
    for it in range(1, maxiter + 1):  # noqa: B007 (it is reported)
        x1, M = system.advance_tangent(x, t0, T / N, N, np.eye(n))
        r = wrap_difference(np.asarray(x1) - x, wrap, period)
        res = float(np.max(np.abs(r)))
        if not math.isfinite(res):
            raise ValueError("the shooting map left the finite range; improve the guess x0, T")
        if res <= tol:
            break
        J = np.asarray(M) - np.eye(n)
        if auto:
            h = 1e-6 * T
            g = (_flow(system, x, t0, T + h, N) - _flow(system, x, t0, T - h, N)) / (2 * h)
            g = wrap_difference(g * 2 * h, wrap, period) / (2 * h)
            A = np.zeros((n + 1, n + 1))
            A[:n, :n] = J
            A[:n, n] = g
            A[n, :n] = g
            rhs = np.concatenate([-r, [0.0]])
            sol = np.linalg.lstsq(A, rhs, rcond=None)[0]
            x = x + sol[:n]
            T = T + sol[n]
            if not T > 0:
                raise ValueError("no periodic orbit found: Newton drove the period T to <= 0; "
                                 "improve the guess x0, T")
        else:
            x = x + np.linalg.lstsq(J, -r, rcond=None)[0]
    else:
        x1 = _flow(system, x, t0, T, N)
        res = float(np.max(np.abs(wrap_difference(x1 - x, wrap, period))))
    return PeriodicOrbit(x0=x, T=float(T), nsteps=N, t0=float(t0), residual=res, iterations=it,
                         converged=res <= tol, wrap=wrap, period=float(period))


@dataclasses.dataclass
class FloquetResult:
    """Floquet multipliers and exponents of a periodic orbit.

    Attributes
    ----------
    multipliers : (q,) complex eigenvalues of the monodromy matrix (physical q = p or full q = n),
        sorted by decreasing modulus. exponents : (q,) ``log|multiplier| / T`` (1/time units), same
        order. trivial : index of the exponent closest to 0 (the phase direction of an autonomous
        flow; None for a non-autonomous system). orbit : the :class:`PeriodicOrbit`. physical : bool.
    """

    multipliers: np.ndarray
    exponents: np.ndarray
    trivial: int | None
    orbit: PeriodicOrbit
    physical: bool

    @property
    def leading(self) -> float:
        """The largest exponent other than the trivial one: < 0 means the orbit is stable."""
        e = np.delete(self.exponents, self.trivial) if self.trivial is not None else self.exponents
        return float(e.max())


def floquet_spectrum(system: System, orbit: PeriodicOrbit, *, physical: bool = True) -> FloquetResult:
    """Floquet multipliers of ``orbit`` from the monodromy matrix (``advance_tangent`` of one period).

    With ``physical=True`` the monodromy is restricted to the physical tangent space at ``x0``:
    ``B0^T M B0`` with ``B0 = tangent_basis(x0)`` (the orbit closes, so the space maps to itself).
    """
    system = check_system(system)
    tm = TangentMap(system, physical=physical)
    B0 = tm.basis(orbit.x0)
    E = np.eye(tm.q)
    _x1, MB = system.advance_tangent(orbit.x0, orbit.t0, orbit.dt, orbit.nsteps,
                                     E if B0 is None else B0)
    A = np.asarray(MB) if B0 is None else B0.T @ np.asarray(MB)
    mult = np.linalg.eigvals(A)
    order = np.argsort(-np.abs(mult), kind="stable")
    mult = mult[order]
    with np.errstate(divide="ignore"):
        expo = np.log(np.abs(mult)) / orbit.T
    trivial = int(np.argmin(np.abs(expo))) if system.autonomous else None
    return FloquetResult(multipliers=mult, exponents=expo, trivial=trivial, orbit=orbit,
                         physical=tm.physical)


def floquet_exponents(system: System, x0: np.ndarray, T: float, *, dt: float | None = None,
                      nsteps: int | None = None, wrap: Sequence[int] = (),
                      period: float = 2 * math.pi, t0: float = 0.0, physical: bool = True,
                      tol: float = 1e-10, maxiter: int = 40) -> FloquetResult:
    """One call: refine the periodic orbit near ``(x0, T)`` (:func:`periodic_orbit`), then :func:`floquet_spectrum`.

    Raises ``ValueError`` if Newton does not converge to ``tol``.
    """
    orb = periodic_orbit(system, x0, T, dt=dt, nsteps=nsteps, wrap=wrap, period=period, t0=t0,
                         tol=tol, maxiter=maxiter)
    if not orb.converged:
        raise ValueError(f"no periodic orbit found near the guess: residual {orb.residual:.3g} > "
                         f"tol {tol:g} after {orb.iterations} Newton iterations; improve x0/T or raise tol")
    return floquet_spectrum(system, orb, physical=physical)


def stability_threshold(leading_exponent: Callable[[float], float], lo: float, hi: float, *,
                        xtol: float = 1e-10) -> float:
    """The parameter in ``[lo, hi]`` where ``leading_exponent(param)`` (e.g. ``FloquetResult.leading``) crosses 0.

    Brent's method; raises ``ValueError`` naming both values if the sign does not change on the bracket.
    """
    flo, fhi = leading_exponent(lo), leading_exponent(hi)
    if not (np.sign(flo) * np.sign(fhi) < 0):
        raise ValueError(f"leading exponent has the same sign at lo={lo:g} ({flo:.3g}) and hi={hi:g} "
                         f"({fhi:.3g}); widen the bracket")
    from scipy.optimize import brentq  # scipy is imported on use: `import analysis` stays fast

    return float(brentq(leading_exponent, lo, hi, xtol=xtol))


def distance_to_orbit(X: np.ndarray, orbit_states: np.ndarray, wrap: Sequence[int] = (),
                      period: float = 2 * math.pi) -> np.ndarray:
    """Distance (Euclidean, angles wrapped) from each state ``X`` (m, n) to the nearest of ``orbit_states`` (s, n)."""
    X = np.atleast_2d(np.asarray(X, dtype=float))
    S = np.asarray(orbit_states, dtype=float)
    D = wrap_difference(X[:, None, :] - S[None, :, :], wrap, period)
    return np.sqrt((D * D).sum(axis=-1)).min(axis=1)
