"""The closure of a geometrically imperfect mechanism: pins, the radical centre, and a consistent engine state (qpos, qvel).

With axles at C_k (the vertices c_k plus their offsets), pin radii r_k and rod lengths R_k, the
pins are P_k = C_k + r_k e^{i(alpha_k + theta_k)} (alpha_k the disks' frame angles, as in the
ideal twin) and the rods close where one point is at distance R_k from every pin. The radical
centre O of the three circles (centre P_k, radius R_k) has the same power
G = |O - P_k|^2 - R_k^2 with respect to each; the mechanism closes exactly where G = 0, and then
O is the free hinge P0. For equal r, R and no offsets, O is the circumcentre and G = rho^2 - R^2
with rho the circumradius: the ideal closure F = rho - R up to the factor rho + R.
"""

from __future__ import annotations

import math

import numpy as np

from linkage import geometry
from linkage.twin import state as st
from linkage.twin.base import _float_array
from linkage.twin.system import TwinSystem

_H = 1e-6  # central-difference step (radians) of the gradient


class Mechanism:
    """The imperfect mechanism of twin parameters ``p`` (their :class:`Imperfections`, or the ideal one)."""

    def __init__(self, p):
        imp = p.imperfections
        off = np.zeros((3, 2))
        rk = np.full(3, p.r)
        Rk = np.full(3, p.R)
        if imp is not None:
            off[:, 0], off[:, 1] = imp.axle_dx, imp.axle_dy
            rk, Rk = imp.lengths(p.r, p.R)
        self.C = geometry.CENTRES[:, 0] + off[:, 0] + 1j * (geometry.CENTRES[:, 1] + off[:, 1])
        self.r = np.asarray(rk, dtype=float)
        self.R = np.asarray(Rk, dtype=float)
        self.scale = float(p.R)

    def pins(self, theta: np.ndarray) -> np.ndarray:
        """Pins P_k (..., 3) as complex numbers at disk angles theta (..., 3)."""
        return self.C + self.r * np.exp(1j * (st.ALPHA + np.asarray(theta, dtype=float)))

    def centre(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(O (...,) complex, G (...,)): the radical centre of the circles (P_k, R_k) and its power."""
        P = self.pins(theta)
        a = 2.0 * (P[..., 1:] - P[..., :1])  # (..., 2) complex rows of the 2x2 system
        b = (np.abs(P[..., 1:]) ** 2 - self.R[1:] ** 2) - (np.abs(P[..., :1]) ** 2 - self.R[0] ** 2)
        det = a[..., 0].real * a[..., 1].imag - a[..., 0].imag * a[..., 1].real
        ox = (b[..., 0] * a[..., 1].imag - a[..., 0].imag * b[..., 1]) / det
        oy = (a[..., 0].real * b[..., 1] - b[..., 0] * a[..., 1].real) / det
        hub = ox + 1j * oy
        G = np.abs(hub - P[..., 0]) ** 2 - self.R[0] ** 2
        return hub, G

    def closure(self, theta) -> float:
        """G(theta) (length^2): zero exactly where the three rods meet."""
        return float(self.centre(np.asarray(theta, dtype=float))[1])

    def gradient(self, theta) -> np.ndarray:
        """dG/dtheta (3,) by central differences."""
        th = np.asarray(theta, dtype=float)
        E = _H * np.eye(3)
        G = self.centre(np.concatenate([th + E, th - E]))[1]
        return (G[:3] - G[3:]) / (2.0 * _H)

    def project(self, theta, omega) -> tuple[np.ndarray, np.ndarray]:
        """(theta, omega) moved onto the closure: Newton along grad G, then omega . grad G = 0."""
        th = np.array(theta, dtype=float)
        for _ in range(50):
            G = self.closure(th)
            g = self.gradient(th)
            th = th - G * g / float(g @ g)
            if abs(G) < 1e-15 * self.scale ** 2:
                break
        else:
            raise ValueError(f"the imperfect mechanism does not close near theta = {theta!r} (|G| = "
                             f"{abs(G):.3g}): its imperfections are too large for this pose")
        g = self.gradient(th)
        om = np.asarray(omega, dtype=float)
        return th, om - (g @ om) / float(g @ g) * g

    def lift_rows(self, TH: np.ndarray, OM: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """qpos, qvel (m, 6) of disk angles and rates (m, 3), unprojected: each rod aimed from its pin at O.

        On the closure (G = 0, grad G . omega = 0) the rod ends meet at P0; off it they miss it, as
        the ideal twin's lift (:func:`linkage.twin.state.lift_arrays`) does. Rates: central
        differences of the aim along omega.
        """
        TH = np.atleast_2d(np.asarray(TH, dtype=float))
        OM = np.atleast_2d(np.asarray(OM, dtype=float))

        def aim(t: np.ndarray) -> np.ndarray:
            hub, _G = self.centre(t)
            return np.angle(hub[..., None] - self.pins(t))

        phi = aim(TH)
        h = 1e-5  # (the tangent map differences these rates again at 1e-5: noise ~1e-6)
        dphi = aim(TH + h * OM) - aim(TH - h * OM)
        dphi = np.remainder(dphi + math.pi, 2 * math.pi) - math.pi
        Q = np.empty((TH.shape[0], st.NQ))
        V = np.empty((TH.shape[0], st.NQ))
        Q[:, st.THETA_IDX] = TH
        Q[:, st.PSI_IDX] = np.mod(phi - st.ALPHA - TH + math.pi, 2 * math.pi) - math.pi
        V[:, st.THETA_IDX] = OM
        V[:, st.PSI_IDX] = dphi / (2.0 * h) - OM
        return Q, V

    def lift(self, theta, omega) -> tuple[np.ndarray, np.ndarray]:
        """The engine state (qpos (6,), qvel (6,)) of the closed mechanism nearest (theta, omega) (3,), (3,)."""
        th, om = self.project(theta, omega)
        Q, V = self.lift_rows(th[None, :], om[None, :])
        return Q[0], V[0]

    def physical_basis(self, x) -> np.ndarray:
        """Orthonormal basis (6, 4) of the perturbations keeping G = 0 and dG/dt = 0 at x (6,) to first order.

        As :func:`linkage.twin.state.physical_basis` with G for F: rows (grad G, 0) and
        (Hess G omega, grad G); Hess G omega by central differences of the gradient along omega.
        """
        x = np.asarray(x, dtype=float)
        th, om = x[:3], x[3:]
        g = self.gradient(th)
        n = float(np.linalg.norm(om))
        h = 1e-4 / max(n, 1e-12)
        Hw = (self._grad(th + h * om) - self._grad(th - h * om)) / (2.0 * h) if n > 0 else np.zeros(3)
        N = np.zeros((2, 6))
        N[0, :3] = g
        N[1, :3] = Hw
        N[1, 3:] = g
        Q, _ = np.linalg.qr(np.concatenate([N.T, np.eye(6)], axis=1), mode="complete")
        return np.ascontiguousarray(Q[:, 2:6])

    def _grad(self, th: np.ndarray) -> np.ndarray:
        """dG/dtheta (3,) by central differences of step 1e-5 (the inner step of the Hessian)."""
        E = 1e-5 * np.eye(3)
        G = self.centre(np.concatenate([th + E, th - E]))[1]
        return (G[:3] - G[3:]) / 2e-5

    def defect(self, x) -> tuple[float, float]:
        """(|G| / (2 R^2), |dG/dt| / (2 R^2)) at the disk state x (6,): about the ideal |F| / R, |dF/dt| / R."""
        x = np.asarray(x, dtype=float)
        d = 2.0 * self.scale ** 2
        return abs(self.closure(x[:3])) / d, abs(float(self.gradient(x[:3]) @ x[3:])) / d

    def rod_ends(self, qpos) -> np.ndarray:
        """Rod ends (3,) complex of the imperfect mechanism at qpos (6,)."""
        q = np.asarray(qpos, dtype=float)
        th = q[st.THETA_IDX]
        return self.pins(th) + self.R * np.exp(1j * (st.ALPHA + th + q[st.PSI_IDX]))


class ImperfectTwinSystem(TwinSystem):
    """The twin of a geometrically imperfect mechanism: :class:`TwinSystem` with the mechanism's own closure.

    A disk state it did not produce is checked against, projected onto and lifted to the
    imperfect mechanism's closure G = 0 (:class:`Mechanism`; the ideal formulas would place the
    rods off its hinge by up to the imperfections, a jolt the engine may not survive), and the
    physical tangent space and the lift's derivative of the tangent map are the mechanism's.
    The observables ``F`` and ``residual`` and the engine's closure check still use the ideal
    mechanism's formulas (``make_twin`` widens ``gap_tol`` by the imperfections' size).
    """

    def __init__(self, p, **kw):
        super().__init__(p, **kw)
        self.mechanism = Mechanism(p)

    def project(self, x) -> np.ndarray:
        """X (6,) moved onto the imperfect mechanism's closure (theta by Newton along grad G, omega projected)."""
        a = _float_array(x, (6,), "x")
        th, om = self.mechanism.project(a[:3], a[3:])
        return np.concatenate([th, om])

    def _entry(self, x):
        a = _float_array(x, (6,), "x")
        hit = self._cache.get(a.tobytes())
        if hit is not None:
            self._cache.move_to_end(a.tobytes())
            return hit
        dG, rate = self.mechanism.defect(a)
        if dG > self.input_tol or rate > self.rate_tol:
            raise ValueError(f"x is off the closure of the imperfect twin (|G|/2R^2 = {dG:.3g} with input_tol = "
                             f"{self.input_tol:g}, rate {rate:.3g} with rate_tol = {self.rate_tol:g}); start "
                             f"from system.initial_state(seed) or move x onto it with system.project(x)")
        q, v = self.mechanism.lift(a[:3], a[3:])
        return q, v, None

    def initial_state(self, seed: int | None = None) -> np.ndarray:
        """The ideal twin's draw (:meth:`TwinSystem.initial_state`) moved onto this mechanism's closure."""
        x = self._disk_initial(seed)
        q, v = self.mechanism.lift(x[:3], x[3:])
        return self._remember(q, v, None)

    def _basis(self, a: np.ndarray) -> np.ndarray:
        memo = self._basis_memo
        if memo is not None and memo[0] == a.tobytes():
            return memo[1]
        B = self.mechanism.physical_basis(a)
        self._basis_memo = (a.tobytes(), B)
        return B

    def _lift_derivative(self, x: np.ndarray, U: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        h = 1e-5
        k = U.shape[1]
        P = np.concatenate([x[None, :] + h * U.T, x[None, :] - h * U.T])
        Q, V = self.mechanism.lift_rows(P[:, :3], P[:, 3:])
        dQ = Q[:k] - Q[k:]
        dQ[:, st.PSI_IDX] = np.remainder(dQ[:, st.PSI_IDX] + math.pi, 2 * math.pi) - math.pi
        return dQ / (2 * h), (V[:k] - V[k:]) / (2 * h)
