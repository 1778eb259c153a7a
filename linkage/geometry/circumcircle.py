"""Pins and the closure F(theta; r, R) = circumradius - R (lengths) of theta (..., 3) radians, with grad (..., 3) and Hessian (..., 3, 3): numpy reference, numba kernels."""

from __future__ import annotations

import math

import numba
import numpy as np

from linkage.geometry.lengths import _check_theta, _real_scalar, check_lengths

TWO_PI = 2.0 * math.pi
#: (3, 2) disk centres c_k = exp(2 pi i k / 3), k = 0, 1, 2 (erratum 1 of docs/errata.md).
CENTRES = np.array([[math.cos(TWO_PI * k / 3.0), math.sin(TWO_PI * k / 3.0)] for k in range(3)])
CENTRES.setflags(write=False)
_CX0, _CX1, _CX2 = (float(CENTRES[k, 0]) for k in range(3))
_CY0, _CY1, _CY2 = (float(CENTRES[k, 1]) for k in range(3))


# --------------------------------------------------------------------------- numpy reference


def _pins(t: np.ndarray, r: float) -> np.ndarray:
    """Pins P_k = c_k (1 - r e^{i theta_k}) as (..., 3, 2), no input checks."""
    c = CENTRES[..., 0] + 1j * CENTRES[..., 1]
    z = c * (1.0 - r * np.exp(1j * t))
    return np.stack([z.real, z.imag], axis=-1)


def pins(theta, r) -> np.ndarray:
    """Pin positions P_k = c_k (1 - r exp(i theta_k)): theta (..., 3) radians -> (..., 3, 2)."""
    rv = _real_scalar("r (pin radius)", r)
    if not 0.0 <= rv < 1.0:
        raise ValueError(f"r (pin radius) must satisfy 0 <= r < 1, got r = {rv!r}")
    return _pins(_check_theta(theta), rv)


def _circum(P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Circumcentre (..., 2) and circumradius (...) of triangles P (..., 3, 2) (complex formula)."""
    z = P[..., 0] + 1j * P[..., 1]
    z1, z2, z3 = z[..., 0], z[..., 1], z[..., 2]
    a2 = np.abs(z1) ** 2
    b2 = np.abs(z2) ** 2
    c2 = np.abs(z3) ** 2
    den = np.conj(z1) * (z2 - z3) + np.conj(z2) * (z3 - z1) + np.conj(z3) * (z1 - z2)
    with np.errstate(divide="ignore", invalid="ignore"):
        Oc = (a2 * (z2 - z3) + b2 * (z3 - z1) + c2 * (z1 - z2)) / den
    rho = np.abs(z1 - Oc)
    return np.stack([Oc.real, Oc.imag], axis=-1), rho


def circumradius(theta, r):
    """Circumradius of the pin triangle P1 P2 P3: theta (..., 3) -> float or (...) array.

    Infinite where the pins are collinear (possible only for r >= 3/4).
    """
    rv, _ = check_lengths(r, 1.0)
    out = _circum(_pins(_check_theta(theta), rv))[1]
    return float(out) if out.ndim == 0 else out


def circumcentre(theta, r) -> np.ndarray:
    """Circumcentre of the pin triangle (the free hinge P0 when closed): theta (..., 3) -> (..., 2)."""
    rv, _ = check_lengths(r, 1.0)
    return _circum(_pins(_check_theta(theta), rv))[0]


def closure(theta, r, R):
    """Closure function F(theta; r, R) = circumradius(P1 P2 P3) - R (lengths), theta (..., 3).

    F = 0 is the exact constraint (eq. 11 of the paper, divided by 4 S^2 and rewritten); returns a
    float for theta of shape (3,), else an array of shape (...).
    """
    rv, Rv = check_lengths(r, R)
    out = _circum(_pins(_check_theta(theta), rv))[1] - Rv
    return float(out) if out.ndim == 0 else out


def _derivs_np(t: np.ndarray, r: float):
    """Reference (numpy, vectorised) circumradius and its theta-derivatives.

    Returns rho (...), grad (..., 3), hess (..., 3, 3), O (..., 2), dO (..., 3, 2) with
    dO[..., j, :] = dO/dtheta_j. Implicit differentiation of |P_k - O|^2 = rho^2 (k = 0, 1, 2),
    the linear systems solved with ``np.linalg.solve``.
    """
    P = _pins(t, r)
    Oc, rho = _circum(P)
    c = CENTRES[..., 0] + 1j * CENTRES[..., 1]
    qz = r * c * np.exp(1j * t)  # P = c - q
    q = np.stack([qz.real, qz.imag], axis=-1)  # (..., 3, 2) = P''
    dP = np.stack([q[..., 1], -q[..., 0]], axis=-1)  # P' = -i q
    D = P - Oc[..., None, :]  # (..., 3, 2)
    B = np.concatenate([D, np.broadcast_to(rho[..., None, None], (*D.shape[:-1], 1))], axis=-1)
    s = np.einsum("...kd,...kd->...k", D, dP)  # D_k . P_k'
    rhs1 = np.eye(3) * s[..., None, :]  # column j: s_j e_j
    sol1 = np.linalg.solve(B, rhs1)  # (..., 3 unknowns, 3 directions)
    dO = np.swapaxes(sol1[..., :2, :], -1, -2)  # (..., 3, 2)
    grad = sol1[..., 2, :]
    # second order: B [O_ij; rho_ij] = rhs_k(i, j)
    eye = np.eye(3)
    # Dk_i = delta_ki P_k' - O_i : (..., k, i, 2)
    Dki = eye[:, :, None] * dP[..., :, None, :] - dO[..., None, :, :]
    rhs2 = np.einsum("...kid,...kjd->...kij", Dki, Dki) - (grad[..., :, None] * grad[..., None, :])[..., None, :, :]
    diag = np.einsum("...kd,...kd->...k", D, q)
    rhs2 = rhs2 + (eye[:, :, None] * eye[:, None, :]) * diag[..., :, None, None]
    sol2 = np.linalg.solve(B, rhs2.reshape((*rhs2.shape[:-2], 9)))
    hess = sol2[..., 2, :].reshape((*sol2.shape[:-2], 3, 3))
    return rho, grad, hess, Oc, dO


def closure_grad(theta, r, R) -> np.ndarray:
    """Gradient dF/dtheta (1/radian, lengths): theta (..., 3) -> (..., 3). Analytic (numpy reference)."""
    rv, _ = check_lengths(r, R)
    return _derivs_np(_check_theta(theta), rv)[1]


def closure_hess(theta, r, R) -> np.ndarray:
    """Hessian d2F/dtheta_i dtheta_j: theta (..., 3) -> (..., 3, 3). Analytic (numpy reference)."""
    rv, _ = check_lengths(r, R)
    return _derivs_np(_check_theta(theta), rv)[2]


# --------------------------------------------------------------------------- numba kernel


@numba.njit(cache=True, fastmath=False)
def _core_nb(theta, r, g, H, aux):
    """Circumradius and derivatives; returns rho (inf/nan for a degenerate triangle).

    Writes g (3,), H (3, 3) and, if aux.size >= 9, aux = (Ox, Oy, dO0x, dO0y, dO1x, dO1y, dO2x,
    dO2y, d) with d = 2 cross(P1 - P0, P2 - P0). No allocation.
    """
    c0 = math.cos(theta[0])
    s0 = math.sin(theta[0])
    c1 = math.cos(theta[1])
    s1 = math.sin(theta[1])
    c2 = math.cos(theta[2])
    s2 = math.sin(theta[2])
    # q_k = r c_k e^{i theta_k}; P_k = c_k - q_k; P_k' = -i q_k = (qy, -qx); P_k'' = q_k
    q0x = r * (_CX0 * c0 - _CY0 * s0)
    q0y = r * (_CX0 * s0 + _CY0 * c0)
    q1x = r * (_CX1 * c1 - _CY1 * s1)
    q1y = r * (_CX1 * s1 + _CY1 * c1)
    q2x = r * (_CX2 * c2 - _CY2 * s2)
    q2y = r * (_CX2 * s2 + _CY2 * c2)
    p0x = _CX0 - q0x
    p0y = _CY0 - q0y
    p1x = _CX1 - q1x
    p1y = _CY1 - q1y
    p2x = _CX2 - q2x
    p2y = _CY2 - q2y
    # circumcentre relative to P0
    bx = p1x - p0x
    by = p1y - p0y
    cx = p2x - p0x
    cy = p2y - p0y
    d = 2.0 * (bx * cy - by * cx)
    bb = bx * bx + by * by
    cc = cx * cx + cy * cy
    ux = (cy * bb - by * cc) / d
    uy = (bx * cc - cx * bb) / d
    rho = math.sqrt(ux * ux + uy * uy)
    # D_k = P_k - O
    d0x = -ux
    d0y = -uy
    d1x = bx - ux
    d1y = by - uy
    d2x = cx - ux
    d2y = cy - uy
    # mu_j = cross(D_{j+1}, D_{j+2}) / (rho d / 2): the row of B^{-1} that gives rho-derivatives
    den = 0.5 * rho * d
    m0 = (d1x * d2y - d1y * d2x) / den
    m1 = (d2x * d0y - d2y * d0x) / den
    m2 = (d0x * d1y - d0y * d1x) / den
    # rows of B^{-1} that give O-derivatives: 2 (y_{j+1} - y_{j+2}) / d, 2 (x_{j+2} - x_{j+1}) / d
    a0x = 2.0 * (p1y - p2y) / d
    a0y = 2.0 * (p2x - p1x) / d
    a1x = 2.0 * (p2y - p0y) / d
    a1y = 2.0 * (p0x - p2x) / d
    a2x = 2.0 * (p0y - p1y) / d
    a2y = 2.0 * (p1x - p0x) / d
    # s_j = D_j . P_j'
    sj0 = d0x * q0y - d0y * q0x
    sj1 = d1x * q1y - d1y * q1x
    sj2 = d2x * q2y - d2y * q2x
    g0 = m0 * sj0
    g1 = m1 * sj1
    g2 = m2 * sj2
    o0x = a0x * sj0
    o0y = a0y * sj0
    o1x = a1x * sj1
    o1y = a1y * sj1
    o2x = a2x * sj2
    o2y = a2y * sj2
    g[0] = g0
    g[1] = g1
    g[2] = g2
    inv_rho = 1.0 / rho
    # H_ij = (O_i.O_j - g_i g_j)/rho - mu_i P_i'.O_j - mu_j P_j'.O_i + delta_ij mu_i (r^2 + D_i.q_i)
    # P_i' . O_j = q_iy O_jx - q_ix O_jy
    t00 = q0y * o0x - q0x * o0y
    t01 = q0y * o1x - q0x * o1y
    t02 = q0y * o2x - q0x * o2y
    t10 = q1y * o0x - q1x * o0y
    t11 = q1y * o1x - q1x * o1y
    t12 = q1y * o2x - q1x * o2y
    t20 = q2y * o0x - q2x * o0y
    t21 = q2y * o1x - q2x * o1y
    t22 = q2y * o2x - q2x * o2y
    rr = r * r
    H[0, 0] = (o0x * o0x + o0y * o0y - g0 * g0) * inv_rho - 2.0 * m0 * t00 \
        + m0 * (rr + d0x * q0x + d0y * q0y)
    H[1, 1] = (o1x * o1x + o1y * o1y - g1 * g1) * inv_rho - 2.0 * m1 * t11 \
        + m1 * (rr + d1x * q1x + d1y * q1y)
    H[2, 2] = (o2x * o2x + o2y * o2y - g2 * g2) * inv_rho - 2.0 * m2 * t22 \
        + m2 * (rr + d2x * q2x + d2y * q2y)
    h01 = (o0x * o1x + o0y * o1y - g0 * g1) * inv_rho - m0 * t01 - m1 * t10
    h02 = (o0x * o2x + o0y * o2y - g0 * g2) * inv_rho - m0 * t02 - m2 * t20
    h12 = (o1x * o2x + o1y * o2y - g1 * g2) * inv_rho - m1 * t12 - m2 * t21
    H[0, 1] = h01
    H[1, 0] = h01
    H[0, 2] = h02
    H[2, 0] = h02
    H[1, 2] = h12
    H[2, 1] = h12
    if aux.shape[0] >= 9:
        aux[0] = p0x + ux
        aux[1] = p0y + uy
        aux[2] = o0x
        aux[3] = o0y
        aux[4] = o1x
        aux[5] = o1y
        aux[6] = o2x
        aux[7] = o2y
        aux[8] = d
    return rho


@numba.njit(cache=True)
def closure_derivs_into_nb(theta, r, R, g, H):
    """Allocation-free F(theta; r, R); writes grad into g (3,) and Hessian into H (3, 3).

    theta (3,) float64 radians; no input checks (callers check once with :func:`check_lengths`).
    """
    return _core_nb(theta, r, g, H, g[:0]) - R


@numba.njit(cache=True)
def closure_derivs_nb(theta, r, R):
    """(F, grad (3,), hess (3, 3)) of F(theta; r, R) = circumradius - R, theta (3,) float64.

    ``@numba.njit(cache=True)``, callable from other njit kernels; no input checks.
    """
    g = np.empty(3)
    H = np.empty((3, 3))
    F = _core_nb(theta, r, g, H, g[:0]) - R
    return F, g, H


def _full(t: np.ndarray, r: float):
    """(rho, grad, hess, O (2,), dO (3, 2), d) from the compiled kernel for one theta (3,)."""
    g = np.empty(3)
    H = np.empty((3, 3))
    aux = np.empty(9)
    rho = _core_nb(np.ascontiguousarray(t, dtype=np.float64), float(r), g, H, aux)
    return rho, g, H, aux[:2].copy(), aux[2:8].reshape(3, 2).copy(), aux[8]
