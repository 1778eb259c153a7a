"""Exact conversions between the disk state (theta, theta_dot) and the twin's qpos/qvel, and the closure gap."""

from __future__ import annotations

import math

import numba
import numpy as np

from linkage import geometry
from linkage.geometry.circumcircle import closure_derivs_nb

#: qpos (= qvel) order of the model's joints: theta1, psi1, theta2, psi2, theta3, psi3 (depth-first
#: body order disk1, rod1, disk2, rod2, disk3, rod3; a test checks it against jnt_qposadr).
THETA_IDX = np.array([0, 2, 4])
PSI_IDX = np.array([1, 3, 5])
NQ = 6
#: Frame angle alpha_k = 2 pi k / 3 + pi of disk k (wrapped), see builder.disk_frame_angle.
ALPHA = np.array([math.atan2(math.sin(a), math.cos(a)) for a in (2 * math.pi * k / 3 + math.pi for k in range(3))])
_C = geometry.CENTRES[:, 0] + 1j * geometry.CENTRES[:, 1]


def _wrap(a: np.ndarray) -> np.ndarray:
    """Angles wrapped to [-pi, pi)."""
    return np.mod(a + math.pi, 2.0 * math.pi) - math.pi


def rod_kinematics(theta: np.ndarray, omega: np.ndarray, r: float) -> tuple[np.ndarray, ...]:
    """Rods aimed from the pins at the circumcentre O of the pin triangle, and their rates.

    theta, omega : (..., 3) disk angles (rad) and angular velocities (rad/time). Returns
    ``(phi, phi_dot, O, O_dot)``: world rod angles (..., 3), their rates (..., 3), the circumcentre
    (..., 2) and its velocity (..., 2). Exact on and off the closure surface (O is the hinge P0
    when F = 0); no projection of omega.
    """
    theta = np.asarray(theta, dtype=float)
    omega = np.asarray(omega, dtype=float)
    q = r * _C * np.exp(1j * theta)  # P_k = c_k - q_k
    P = _C - q
    qx, qy = q.real, q.imag
    # dP_k/dt = -i q_k omega_k
    Pdx, Pdy = qy * omega, -qx * omega
    z1, z2, z3 = P[..., 0], P[..., 1], P[..., 2]
    a2, b2, c2 = np.abs(z1) ** 2, np.abs(z2) ** 2, np.abs(z3) ** 2
    den = np.conj(z1) * (z2 - z3) + np.conj(z2) * (z3 - z1) + np.conj(z3) * (z1 - z2)
    Oc = (a2 * (z2 - z3) + b2 * (z3 - z1) + c2 * (z1 - z2)) / den  # circumcentre (complex)
    Dx = Oc.real[..., None] - P.real
    Dy = Oc.imag[..., None] - P.imag
    # (P_0 - P_k) . O_dot = D_k . Pdot_k - D_0 . Pdot_0, k = 1, 2
    s = Dx * Pdx + Dy * Pdy
    a11 = P.real[..., 0] - P.real[..., 1]
    a12 = P.imag[..., 0] - P.imag[..., 1]
    a21 = P.real[..., 0] - P.real[..., 2]
    a22 = P.imag[..., 0] - P.imag[..., 2]
    b1 = s[..., 1] - s[..., 0]
    b2_ = s[..., 2] - s[..., 0]
    det = a11 * a22 - a12 * a21
    Ox_dot = (b1 * a22 - a12 * b2_) / det
    Oy_dot = (a11 * b2_ - a21 * b1) / det
    Ddx = Ox_dot[..., None] - Pdx
    Ddy = Oy_dot[..., None] - Pdy
    phi = np.arctan2(Dy, Dx)
    phi_dot = (Dx * Ddy - Dy * Ddx) / (Dx * Dx + Dy * Dy)
    return phi, phi_dot, np.stack([Oc.real, Oc.imag], axis=-1), np.stack([Ox_dot, Oy_dot], axis=-1)


def lift_arrays(theta, omega, r: float, R: float) -> tuple[np.ndarray, np.ndarray]:
    """qpos, qvel (..., 6) of the mechanism at disk angles theta and rates omega (..., 3).

    The disk joints get theta and omega unchanged; the rod joints ``psi_k = phi_k - alpha_k - theta_k``
    (wrapped to [-pi, pi)) point each rod at the circumcentre of the pins, with the matching rates.
    On the closure surface (F = 0, grad F . omega = 0) the rod ends meet at P0 and the constraints
    and their velocities vanish to round-off. ``R`` is unused (rods have length R by construction)
    but kept for a uniform signature.
    """
    del R
    theta = np.asarray(theta, dtype=float)
    omega = np.asarray(omega, dtype=float)
    phi, phi_dot, _O, _Od = rod_kinematics(theta, omega, r)
    shape = (*theta.shape[:-1], NQ)
    qpos = np.empty(shape)
    qvel = np.empty(shape)
    qpos[..., THETA_IDX] = theta
    qpos[..., PSI_IDX] = _wrap(phi - ALPHA - theta)
    qvel[..., THETA_IDX] = omega
    qvel[..., PSI_IDX] = phi_dot - omega
    return qpos, qvel


def disk_state(qpos: np.ndarray, qvel: np.ndarray) -> np.ndarray:
    """The disk state x = (theta1..3, theta_dot1..3), (..., 6), of qpos, qvel (..., 6). Exact (a copy)."""
    qpos = np.asarray(qpos, dtype=float)
    qvel = np.asarray(qvel, dtype=float)
    return np.concatenate([qpos[..., THETA_IDX], qvel[..., THETA_IDX]], axis=-1)


def rod_ends(qpos: np.ndarray, r: float, R: float) -> np.ndarray:
    """World positions (..., 3, 2) of the rod ends P0 (rod1), end2, end3 at qpos (..., 6)."""
    qpos = np.asarray(qpos, dtype=float)
    theta = qpos[..., THETA_IDX]
    pins = _C * (1.0 - r * np.exp(1j * theta))
    ends = pins + R * np.exp(1j * (ALPHA + theta + qpos[..., PSI_IDX]))
    return np.stack([ends.real, ends.imag], axis=-1)


_CX = [float(c) for c in geometry.CENTRES[:, 0]]
_CY = [float(c) for c in geometry.CENTRES[:, 1]]
_AL = [float(a) for a in ALPHA]


def _gap1(q, r: float, R: float) -> float:
    """closure_gap of one qpos (6,), in plain floats (the per-call path of the system)."""
    ex, ey = [], []
    for k in range(3):
        th = float(q[2 * k])
        ph = _AL[k] + th + float(q[2 * k + 1])
        cx, cy = _CX[k], _CY[k]
        ct, sn = math.cos(th), math.sin(th)
        # P_k = c_k (1 - r e^{i theta}) ; end = P_k + R e^{i phi}
        ex.append(cx - r * (cx * ct - cy * sn) + R * math.cos(ph))
        ey.append(cy - r * (cx * sn + cy * ct) + R * math.sin(ph))
    d2 = math.hypot(ex[1] - ex[0], ey[1] - ey[0])
    d3 = math.hypot(ex[2] - ex[0], ey[2] - ey[0])
    return max(d2, d3) / R


def closure_gap(qpos: np.ndarray, r: float, R: float) -> np.ndarray:
    """Closure residual of the mechanism relative to R: max_k |end_k - P0| / R over k = 2, 3; qpos (..., 6) -> (...)."""
    if np.ndim(qpos) == 1:
        return np.float64(_gap1(qpos, r, R))
    e = rod_ends(qpos, r, R)
    d2 = np.linalg.norm(e[..., 1, :] - e[..., 0, :], axis=-1)
    d3 = np.linalg.norm(e[..., 2, :] - e[..., 0, :], axis=-1)
    return np.maximum(d2, d3) / R


def project_theta(theta, r: float, R: float) -> np.ndarray:
    """A point (3,) of the closure surface F = 0 near theta (3,) (Newton along grad F, linkage.geometry.place)."""
    return geometry.place(np.asarray(theta, dtype=float), r, R).theta


def project_omega(theta, omega, r: float, R: float) -> np.ndarray:
    """Omega (3,) projected on the tangent plane grad F . omega = 0 at theta (3,)."""
    return geometry.project_velocity(np.asarray(theta, dtype=float), np.asarray(omega, dtype=float), r, R)


def surface_defect(x: np.ndarray, r: float, R: float) -> tuple[float, float]:
    """(|F(theta)| / R, |dF/dt| / R = |grad F . omega| / R) of the disk state x (6,) (per time unit)."""
    F, g, _H = geometry.closure_derivs_nb(np.ascontiguousarray(x[:3], dtype=float), r, R)
    return abs(float(F)) / R, abs(float(g @ x[3:])) / R


def project_state(x, r: float, R: float) -> np.ndarray:
    """The disk state (6,) on the closure surface nearest x (6,): theta by Newton, omega by projection."""
    x = np.asarray(x, dtype=float)
    th = project_theta(x[:3], r, R)
    return np.concatenate([th, project_omega(th, x[3:], r, R)])


def physical_basis(x: np.ndarray, r: float, R: float) -> np.ndarray:
    """Orthonormal basis (6, 4) of the physical tangent space at the disk state x (6,).

    The perturbations (d theta, d omega) that keep F = 0 and dF/dt = grad F . omega = 0 to first
    order: grad F . d theta = 0 and (Hess F omega) . d theta + grad F . d omega = 0. Compiled
    (:func:`physical_basis_nb`); ``physical_basis_np`` is the numpy reference the tests hold it to.
    """
    return physical_basis_nb(np.ascontiguousarray(x, dtype=np.float64), float(r), float(R))


def physical_basis_np(x: np.ndarray, r: float, R: float) -> np.ndarray:
    """The numpy reference of :func:`physical_basis`: (6, 4) from a complete QR of [N^T | I] (6, 8)."""
    _F, g, H = geometry.closure_derivs_nb(np.ascontiguousarray(x[:3], dtype=float), r, R)
    N = np.zeros((2, 6))
    N[0, :3] = g
    N[1, :3] = H @ x[3:]
    N[1, 3:] = g
    # complete orthonormal basis: QR of [N^T | I]; the last 4 columns span the null space of N
    Q, _ = np.linalg.qr(np.concatenate([N.T, np.eye(6)], axis=1), mode="complete")
    return np.ascontiguousarray(Q[:, 2:6])


# --------------------------------------------------------------------------- compiled kernels
# The per-interval work of the tangent map (the physical basis and the lift's derivative along it)
# in numba: in numpy they cost ~0.7 ms per QR interval, a third of 100 engine steps (docs/twin.md).

_CXA = np.ascontiguousarray(geometry.CENTRES[:, 0], dtype=np.float64)
_CYA = np.ascontiguousarray(geometry.CENTRES[:, 1], dtype=np.float64)
_ALA = np.ascontiguousarray(ALPHA, dtype=np.float64)


@numba.njit(cache=True)
def physical_basis_nb(x, r, R):  # pragma: no cover (compiled)
    """(6, 4) orthonormal basis of the physical tangent space at the disk state x (6,).

    The null space of N = [[grad F, 0], [Hess F omega, grad F]] from the QR of [N^T | I] (6, 8).
    """
    _F, g, H = closure_derivs_nb(x[:3].copy(), r, R)
    M = np.zeros((6, 8))
    for i in range(3):
        M[i, 0] = g[i]
        M[3 + i, 1] = g[i]
        hw = 0.0
        for j in range(3):
            hw += H[i, j] * x[3 + j]
        M[i, 1] = hw
    for i in range(6):
        M[i, 2 + i] = 1.0
    Q, _R = np.linalg.qr(M)  # (6, 6): complete, as M has more columns than rows
    return np.ascontiguousarray(Q[:, 2:6])


@numba.njit(cache=True)
def _wrap_nb(a):  # pragma: no cover (compiled)
    """The angle a wrapped to [-pi, pi) (as :func:`_wrap`)."""
    return np.mod(a + math.pi, 2.0 * math.pi) - math.pi


@numba.njit(cache=True)
def _lift_into(th, om, r, q, v):  # pragma: no cover (compiled)
    """The lift of (theta, omega) (3,) each into qpos q (6,) and qvel v (6,): :func:`lift_arrays` for one state."""
    Px = np.empty(3)
    Py = np.empty(3)
    Pdx = np.empty(3)
    Pdy = np.empty(3)
    z = np.empty(3, dtype=np.complex128)
    for k in range(3):
        ct, sn = math.cos(th[k]), math.sin(th[k])
        qx = r * (_CXA[k] * ct - _CYA[k] * sn)  # q_k = r c_k e^{i theta_k}; P_k = c_k - q_k
        qy = r * (_CXA[k] * sn + _CYA[k] * ct)
        Px[k] = _CXA[k] - qx
        Py[k] = _CYA[k] - qy
        Pdx[k] = qy * om[k]
        Pdy[k] = -qx * om[k]
        z[k] = complex(Px[k], Py[k])
    z1, z2, z3 = z[0], z[1], z[2]
    a2 = Px[0] * Px[0] + Py[0] * Py[0]
    b2 = Px[1] * Px[1] + Py[1] * Py[1]
    c2 = Px[2] * Px[2] + Py[2] * Py[2]
    den = np.conj(z1) * (z2 - z3) + np.conj(z2) * (z3 - z1) + np.conj(z3) * (z1 - z2)
    Oc = (a2 * (z2 - z3) + b2 * (z3 - z1) + c2 * (z1 - z2)) / den
    Ox, Oy = Oc.real, Oc.imag
    Dx = np.empty(3)
    Dy = np.empty(3)
    sdot = np.empty(3)
    for k in range(3):
        Dx[k] = Ox - Px[k]
        Dy[k] = Oy - Py[k]
        sdot[k] = Dx[k] * Pdx[k] + Dy[k] * Pdy[k]
    a11 = Px[0] - Px[1]
    a12 = Py[0] - Py[1]
    a21 = Px[0] - Px[2]
    a22 = Py[0] - Py[2]
    b1 = sdot[1] - sdot[0]
    b2_ = sdot[2] - sdot[0]
    det = a11 * a22 - a12 * a21
    Oxd = (b1 * a22 - a12 * b2_) / det
    Oyd = (a11 * b2_ - a21 * b1) / det
    for k in range(3):
        ddx = Oxd - Pdx[k]
        ddy = Oyd - Pdy[k]
        phi = math.atan2(Dy[k], Dx[k])
        phid = (Dx[k] * ddy - Dy[k] * ddx) / (Dx[k] * Dx[k] + Dy[k] * Dy[k])
        q[2 * k] = th[k]
        q[2 * k + 1] = _wrap_nb(phi - _ALA[k] - th[k])
        v[2 * k] = om[k]
        v[2 * k + 1] = phid - om[k]


@numba.njit(cache=True)
def lift_derivative_nb(x, U, r, h):  # pragma: no cover (compiled)
    """Central differences (dqpos (k, 6), dqvel (k, 6)) of the lift at the disk state x (6,) along U (6, k), step h.

    The rod angles' differences are wrapped to [-pi, pi) (the lift wraps psi). Error ~h^2 of the
    lift's third derivative plus 1e-16 / h of round-off.
    """
    k = U.shape[1]
    dQ = np.empty((k, 6))
    dV = np.empty((k, 6))
    thp = np.empty(3)
    omp = np.empty(3)
    thm = np.empty(3)
    omm = np.empty(3)
    qp = np.empty(6)
    vp = np.empty(6)
    qm = np.empty(6)
    vm = np.empty(6)
    for j in range(k):
        for i in range(3):
            thp[i] = x[i] + h * U[i, j]
            thm[i] = x[i] - h * U[i, j]
            omp[i] = x[3 + i] + h * U[3 + i, j]
            omm[i] = x[3 + i] - h * U[3 + i, j]
        _lift_into(thp, omp, r, qp, vp)
        _lift_into(thm, omm, r, qm, vm)
        for i in range(6):
            d = qp[i] - qm[i]
            if i % 2 == 1:
                d = _wrap_nb(d)
            dQ[j, i] = d / (2.0 * h)
            dV[j, i] = (vp[i] - vm[i]) / (2.0 * h)
    return dQ, dV
