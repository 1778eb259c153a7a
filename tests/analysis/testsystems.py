"""Test systems with known answers (flows and maps) implementing analysis.System, one set of numba kernels."""

from __future__ import annotations

import math

import numba
import numpy as np

# flow kinds
LINEAR, LORENZ, ROSSLER, HENON_HEILES, SL_CART, SL_POLAR, SCALAR_PERIODIC, CLORENZ, FORCED_OSC = range(9)
# map kinds
LINEAR_MAP, HENON, CAT = range(3)


@numba.njit(cache=True)
def _rhs(kind, x, t, p, out):
    if kind == LINEAR:
        n = x.size
        for i in range(n):
            s = 0.0
            for j in range(n):
                s += p[i * n + j] * x[j]
            out[i] = s
    elif kind == LORENZ or kind == CLORENZ:
        out[0] = p[0] * (x[1] - x[0])
        out[1] = x[0] * (p[1] - x[2]) - x[1]
        out[2] = x[0] * x[1] - p[2] * x[2]
        if kind == CLORENZ:
            # z' = grad g . y' + c (z - g),  g(y) = sin(0.2 y1) + 0.1 y2
            g = math.sin(0.2 * x[0]) + 0.1 * x[1]
            out[3] = 0.2 * math.cos(0.2 * x[0]) * out[0] + 0.1 * out[1] + p[3] * (x[3] - g)
    elif kind == ROSSLER:
        out[0] = -x[1] - x[2]
        out[1] = x[0] + p[0] * x[1]
        out[2] = p[1] + x[2] * (x[0] - p[2])
    elif kind == HENON_HEILES:
        out[0] = x[2]
        out[1] = x[3]
        out[2] = -x[0] - 2.0 * x[0] * x[1]
        out[3] = -x[1] - x[0] * x[0] + x[1] * x[1]
    elif kind == SL_CART:
        r2 = x[0] * x[0] + x[1] * x[1]
        a, w, b = p[0], p[1], p[2]
        out[0] = a * x[0] - w * x[1] - r2 * (x[0] - b * x[1])
        out[1] = w * x[0] + a * x[1] - r2 * (b * x[0] + x[1])
    elif kind == SL_POLAR:
        out[0] = p[0] * x[0] - x[0] ** 3
        out[1] = p[1] - p[2] * x[0] * x[0]
    elif kind == SCALAR_PERIODIC:
        out[0] = (p[0] + p[1] * math.cos(p[2] * t)) * x[0]
    elif kind == FORCED_OSC:
        out[0] = x[1]
        out[1] = -2.0 * p[0] * x[1] - p[1] * p[1] * x[0] + p[2] * math.cos(p[3] * t)


@numba.njit(cache=True)
def _jac(kind, x, t, p, J):
    J[:, :] = 0.0
    if kind == LINEAR:
        n = x.size
        for i in range(n):
            for j in range(n):
                J[i, j] = p[i * n + j]
    elif kind == LORENZ or kind == CLORENZ:
        J[0, 0] = -p[0]
        J[0, 1] = p[0]
        J[1, 0] = p[1] - x[2]
        J[1, 1] = -1.0
        J[1, 2] = -x[0]
        J[2, 0] = x[1]
        J[2, 1] = x[0]
        J[2, 2] = -p[2]
        if kind == CLORENZ:
            f0 = p[0] * (x[1] - x[0])
            gy0 = 0.2 * math.cos(0.2 * x[0])
            gy1 = 0.1
            for j in range(3):
                J[3, j] = gy0 * J[0, j] + gy1 * J[1, j]
            J[3, 0] += -0.04 * math.sin(0.2 * x[0]) * f0 - p[3] * gy0
            J[3, 1] += -p[3] * gy1
            J[3, 3] = p[3]
    elif kind == ROSSLER:
        J[0, 1] = -1.0
        J[0, 2] = -1.0
        J[1, 0] = 1.0
        J[1, 1] = p[0]
        J[2, 0] = x[2]
        J[2, 2] = x[0] - p[2]
    elif kind == HENON_HEILES:
        J[0, 2] = 1.0
        J[1, 3] = 1.0
        J[2, 0] = -1.0 - 2.0 * x[1]
        J[2, 1] = -2.0 * x[0]
        J[3, 0] = -2.0 * x[0]
        J[3, 1] = -1.0 + 2.0 * x[1]
    elif kind == SL_CART:
        a, w, b = p[0], p[1], p[2]
        r2 = x[0] * x[0] + x[1] * x[1]
        u = x[0] - b * x[1]
        v = b * x[0] + x[1]
        J[0, 0] = a - r2 - 2 * x[0] * u
        J[0, 1] = -w + r2 * b - 2 * x[1] * u
        J[1, 0] = w - r2 * b - 2 * x[0] * v
        J[1, 1] = a - r2 - 2 * x[1] * v
    elif kind == SL_POLAR:
        J[0, 0] = p[0] - 3 * x[0] * x[0]
        J[1, 0] = -2 * p[2] * x[0]
    elif kind == SCALAR_PERIODIC:
        J[0, 0] = p[0] + p[1] * math.cos(p[2] * t)
    elif kind == FORCED_OSC:
        J[0, 1] = 1.0
        J[1, 0] = -p[1] * p[1]
        J[1, 1] = -2.0 * p[0]


@numba.njit(cache=True)
def _flow_tangent(kind, x0, t, dt, nsteps, p, V0):
    """RK4 of the state and of the variational equation (the exact Jacobian of the RK4 step)."""
    n = x0.size
    m = V0.shape[1]
    x = x0.copy()
    V = V0.copy()
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    xs = np.empty(n)
    J = np.empty((n, n))
    K1 = np.empty((n, m))
    K2 = np.empty((n, m))
    K3 = np.empty((n, m))
    K4 = np.empty((n, m))
    for s in range(nsteps):
        tt = t + s * dt
        _rhs(kind, x, tt, p, k1)
        if m:
            _jac(kind, x, tt, p, J)
            K1[:, :] = J @ V
        xs[:] = x + 0.5 * dt * k1
        _rhs(kind, xs, tt + 0.5 * dt, p, k2)
        if m:
            _jac(kind, xs, tt + 0.5 * dt, p, J)
            K2[:, :] = J @ (V + 0.5 * dt * K1)
        xs[:] = x + 0.5 * dt * k2
        _rhs(kind, xs, tt + 0.5 * dt, p, k3)
        if m:
            _jac(kind, xs, tt + 0.5 * dt, p, J)
            K3[:, :] = J @ (V + 0.5 * dt * K2)
        xs[:] = x + dt * k3
        _rhs(kind, xs, tt + dt, p, k4)
        if m:
            _jac(kind, xs, tt + dt, p, J)
            K4[:, :] = J @ (V + dt * K3)
            V += dt / 6.0 * (K1 + 2.0 * K2 + 2.0 * K3 + K4)
        x += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        if kind == CLORENZ:  # keep the state on its (transversally unstable) invariant surface
            x[3] = math.sin(0.2 * x[0]) + 0.1 * x[1]
    return x, V


@numba.njit(cache=True)
def _map_tangent(kind, x0, nsteps, p, V0):
    n = x0.size
    x = x0.copy()
    V = V0.copy()
    J = np.zeros((n, n))
    y = np.empty(n)
    for _ in range(nsteps):
        if kind == LINEAR_MAP:
            for i in range(n):
                s = 0.0
                for j in range(n):
                    J[i, j] = p[i * n + j]
                    s += p[i * n + j] * x[j]
                y[i] = s
        elif kind == HENON:
            J[0, 0] = -2.0 * p[0] * x[0]
            J[0, 1] = 1.0
            J[1, 0] = p[1]
            J[1, 1] = 0.0
            y[0] = 1.0 - p[0] * x[0] * x[0] + x[1]
            y[1] = p[1] * x[0]
        elif kind == CAT:
            e = p[0]
            c = math.cos(2 * math.pi * x[0])
            J[0, 0] = 2.0 + e * c
            J[0, 1] = 1.0
            J[1, 0] = 1.0 + e * c
            J[1, 1] = 1.0
            s = e * math.sin(2 * math.pi * x[0]) / (2 * math.pi)
            y[0] = (2.0 * x[0] + x[1] + s) % 1.0
            y[1] = (x[0] + x[1] + s) % 1.0
        if V.shape[1]:
            V = J @ V
        x[:] = y
    return x, V


class _Base:
    """Shared parts of the test systems (analysis.System)."""

    autonomous = True
    phys_dim: int
    dim: int

    def __init__(self, name, kind, p, x0, *, autonomous=True, scale=1e-3):
        self.name = name
        self.kind = int(kind)
        self.p = np.ascontiguousarray(p, dtype=float)
        self.x0 = np.array(x0, dtype=float)
        self.dim = self.x0.size
        self.phys_dim = self.dim
        self.autonomous = autonomous
        self.scale = scale
        self.params = {"kind": int(kind), "p": self.p.tolist()}
        self.calls = 0

    def initial_state(self, seed=None):
        rng = np.random.default_rng(seed)
        return self.project(self.x0 + self.scale * rng.standard_normal(self.dim))

    def project(self, x):
        return x

    def advance(self, x, t, dt, nsteps):
        x1, _ = self.advance_tangent(x, t, dt, nsteps, np.zeros((self.dim, 0)))
        return x1

    def tangent_basis(self, x):
        return np.eye(self.dim)

    def observe(self, X, t):
        X = np.atleast_2d(X)
        out = {f"x{i}": X[:, i] for i in range(self.dim)}
        out["W"] = 0.5 * np.sum(X * X, axis=1)
        return out


class Flow(_Base):
    """An ODE integrated by RK4 (state and variational equation)."""

    def advance_tangent(self, x, t, dt, nsteps, V):
        x = np.asarray(x, dtype=float)
        if not np.all(np.isfinite(x)):
            raise ValueError("x is not finite")
        self.calls += 1
        V = np.ascontiguousarray(V, dtype=float)
        x1, V1 = _flow_tangent(self.kind, x, float(t), float(dt), int(nsteps), self.p, V)
        if not np.all(np.isfinite(x1)):
            raise ValueError("state left the finite range")
        return x1, V1

    def divergence(self, x, t):
        J = np.empty((self.dim, self.dim))
        _jac(self.kind, np.asarray(x, dtype=float), float(t), self.p, J)
        return float(np.trace(J))

    def rhs(self, x, t=0.0):
        out = np.empty(self.dim)
        _rhs(self.kind, np.asarray(x, dtype=float), float(t), self.p, out)
        return out


class Map(_Base):
    """An iterated map; each step advances time by dt (use dt = 1: exponents per iteration)."""

    def advance_tangent(self, x, t, dt, nsteps, V):
        self.calls += 1
        V = np.ascontiguousarray(V, dtype=float)
        return _map_tangent(self.kind, np.asarray(x, dtype=float), int(nsteps), self.p, V)


class ConstrainedLorenz(Flow):
    """Lorenz (y) plus z on the invariant surface z = g(y) = sin(0.2 y1) + 0.1 y2, transversally unstable at rate c.

    The state is projected back onto the surface after every step (as the constrained linkage
    models do); the tangent vectors are not. Physical exponents: Lorenz's (3 of them); the
    unrestricted spectrum adds c (the non-physical direction).
    """

    def __init__(self, c=5.0):
        super().__init__("clorenz", CLORENZ, [10.0, 28.0, 8.0 / 3.0, c], [1.0, 1.0, 20.0, 0.0], scale=1.0)
        self.phys_dim = 3

    def project(self, x):
        x = x.copy()
        x[3] = math.sin(0.2 * x[0]) + 0.1 * x[1]
        return x

    def tangent_basis(self, x):
        G = np.zeros((4, 3))
        G[:3, :3] = np.eye(3)
        G[3, :] = [0.2 * math.cos(0.2 * x[0]), 0.1, 0.0]
        return np.linalg.qr(G)[0]


def lorenz():
    return Flow("lorenz", LORENZ, [10.0, 28.0, 8.0 / 3.0], [1.0, 1.0, 20.0], scale=1.0)


def rossler(a=0.2, b=0.2, c=5.7):
    return Flow("rossler", ROSSLER, [a, b, c], [1.0, 1.0, 0.0], scale=0.1)


def henon_heiles(E=0.15):
    """Henon-Heiles at energy E from a chaotic-sea start (x=0, y=-0.2, px from E, py=0.1)."""
    y, py = -0.2, 0.1
    V = 0.5 * y * y - y**3 / 3.0
    px = math.sqrt(2 * (E - V) - py * py)
    s = Flow("henon-heiles", HENON_HEILES, [], [0.0, y, px, py], scale=0.0)
    s.E = E
    return s


def hh_energy(X):
    X = np.atleast_2d(X)
    q1, q2, p1, p2 = X.T
    return 0.5 * (p1**2 + p2**2 + q1**2 + q2**2) + q1**2 * q2 - q2**3 / 3.0


def linear_flow(A, x0=None):
    A = np.asarray(A, dtype=float)
    n = A.shape[0]
    return Flow("linear", LINEAR, A.ravel(), np.ones(n) if x0 is None else x0, scale=0.1)


def linear_map(A, x0=None):
    A = np.asarray(A, dtype=float)
    n = A.shape[0]
    return Map("linear-map", LINEAR_MAP, A.ravel(), np.ones(n) if x0 is None else x0, scale=0.1)


def stuart_landau(a=1.0, w=2.0, b=0.5):
    return Flow("stuart-landau", SL_CART, [a, w, b], [math.sqrt(a), 0.0], scale=0.0)


def stuart_landau_polar(a=1.0, w=2.0, b=0.5):
    return Flow("stuart-landau-polar", SL_POLAR, [a, w, b], [math.sqrt(a), 0.0], scale=0.0)


def scalar_periodic(a=-0.3, b=2.0, W=1.3):
    return Flow("scalar-periodic", SCALAR_PERIODIC, [a, b, W], [1.0], autonomous=False, scale=0.0)


def forced_oscillator(gamma=0.1, w0=1.0, F=1.0, W=1.4):
    return Flow("forced-osc", FORCED_OSC, [gamma, w0, F, W], [0.0, 0.0], autonomous=False, scale=0.0)


def henon_map(a=1.4, b=0.3):
    return Map("henon", HENON, [a, b], [0.1, 0.1], scale=0.01)


def cat_map(eps=0.1):
    return Map("cat", CAT, [eps], [0.3, 0.6], scale=0.01)
