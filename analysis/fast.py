"""The compiled fast path of the analysis tools: Benettin's loop, QR and projection in the system's kernel.

A system that offers ``tangent_qr`` (see :class:`analysis.system.System`, "Optional") runs whole
stretches of re-orthonormalisation intervals in one compiled call: the tangent steps, the
projection onto the physical tangent space and the QR factorisation ``V = Q R`` of every interval.
The tools then only sum logarithms (Lyapunov spectra) or iterate small triangles backwards (the
angle criterion and the CLVs), in compiled loops here. Frames are kept in state coordinates
(``(n, k)`` columns inside the physical tangent space when ``physical``): an orthonormal basis of
that space is an isometry, so exponents, norms and angles are those of the generic loop in
``tangent_basis`` coordinates. The triangles give everything the backward passes need:

* the adjoint vector (angle criterion): with full frames ``F_k`` (``q`` columns, ``F_k[:, 0]``
  the forward vector) and ``A_k F_k = F_{k+1} R_k``, the adjoint ``u_k ~ A_k^T u_{k+1}`` has the
  frame coordinates ``a_k = F_k^T u_k ~ R_k^T a_{k+1}``, and ``phi_k = arcsin |a_k[0]|``;
* the CLVs: ``c_k = R_k^{-1} c_{k+1}``, and the angles between CLVs are those between the columns
  of ``c_k`` (``Q_k`` is an isometry), so no vector of state space is needed.

Calls are chunked (at most :data:`CHUNK` intervals) for progress reports and Ctrl-C.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numba
import numpy as np

from analysis.tangent import _householder_qr

#: Most intervals per compiled call (a fraction of a second; progress and Ctrl-C between calls).
CHUNK = 4096
#: Least default checkpoint segment (intervals) of the angle criterion and the CLVs on the fast path:
#: their triangles cost (q^2 + 2) floats per interval, 300 kB at q = 6, for few compiled calls.
FAST_CHECKPOINT = 1024


def fast_qr(system: Any, *, store_vectors: bool = False) -> Callable | None:
    """The system's compiled Benettin loop ``tangent_qr`` if it has one (and the caller can use it), else None."""
    if store_vectors:
        return None
    fn = getattr(system, "tangent_qr", None)
    return fn if callable(fn) else None


def run_qr(fn: Callable, x: np.ndarray, t: float, dt: float, every: int, nint: int, V: np.ndarray,
           physical: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``nint`` intervals of ``every`` steps from ``(x, t)`` with frame ``V`` (n, k), in chunks.

    Returns ``(x (n,), Q (n, k), R (nint, k, k), div (nint,))`` as one call of ``fn`` would; raises
    ``ValueError`` on non-finite tangent vectors (reduce dt or the interval).
    """
    k = V.shape[1]
    Rs = np.empty((nint, k, k))
    div = np.empty(nint)
    done = 0
    while done < nint:
        m = min(CHUNK, nint - done)
        x, V, Rs[done:done + m], div[done:done + m] = fn(x, t + done * every * dt, dt, every, m, V,
                                                         physical=physical)
        done += m
    check_finite(Rs)
    return x, V, Rs, div


def check_finite(Rs: np.ndarray) -> None:
    """Raise ``ValueError`` if the triangles ``Rs`` hold a non-finite number (an overflowing tangent map)."""
    if not np.all(np.isfinite(Rs)):
        raise ValueError("non-finite tangent vectors: reduce dt or the re-orthonormalisation interval "
                         "(ortho_every / every)")


def log_diagonal(Rs: np.ndarray) -> np.ndarray:
    """``log R_jj`` of triangles ``Rs`` (m, k, k) -> (m, k); ``-inf`` for an annihilated direction."""
    with np.errstate(divide="ignore"):
        return np.log(np.diagonal(Rs, axis1=1, axis2=2))


def complete_frame(c: np.ndarray) -> np.ndarray:
    """An orthogonal (q, q) matrix whose first column is the unit vector ``c`` (q,) (Householder)."""
    q = c.shape[0]
    Q = np.linalg.qr(c.reshape(q, 1), mode="complete")[0]
    if Q[:, 0] @ c < 0:
        Q[:, 0] = -Q[:, 0]
    return Q


@numba.njit(cache=True)
def adjoint_backward(Rs, a):  # pragma: no cover (compiled)
    """Adjoint frame coordinates backwards over triangles Rs (m, q, q) from a (q,) at the end.

    Returns (a at the start (q,), phi (m,) = arcsin |a_i[0]| after interval i's step, log (m,) of
    the growth |R_i^T a_{i+1}|).
    """
    m, q = Rs.shape[0], Rs.shape[1]
    phi = np.empty(m)
    logs = np.empty(m)
    a = a.copy()
    w = np.empty(q)
    for i in range(m - 1, -1, -1):
        nrm = 0.0
        for r in range(q):
            s = 0.0
            for j in range(r + 1):
                s += Rs[i, j, r] * a[j]
            w[r] = s
            nrm += s * s
        nrm = math.sqrt(nrm)
        for r in range(q):
            a[r] = w[r] / nrm
        logs[i] = math.log(nrm)
        phi[i] = math.asin(min(1.0, abs(a[0])))
    return a, phi, logs


@numba.njit(cache=True)
def clv_backward(Rs, c, out):  # pragma: no cover (compiled)
    """``c_i = R_i^{-1} c_{i+1}`` (columns normalised) backwards over Rs (m, k, k); c_i into out[i].

    Returns c at the start (k, k).
    """
    m, k = Rs.shape[0], Rs.shape[1]
    c = c.copy()
    for i in range(m - 1, -1, -1):
        R = Rs[i]
        for col in range(k):
            for r in range(k - 1, -1, -1):
                s = c[r, col]
                for j in range(r + 1, k):
                    s -= R[r, j] * out[i, j, col]
                out[i, r, col] = s / R[r, r]
            nrm = 0.0
            for r in range(k):
                nrm += out[i, r, col] * out[i, r, col]
            nrm = math.sqrt(nrm)
            for r in range(k):
                out[i, r, col] /= nrm
        c[:, :] = out[i]
    return c


@numba.njit(cache=True, error_model="numpy")
def clv_angles(cs, ia, ib, pair_out, split_out):  # pragma: no cover (compiled)
    """Pair and split angles of the coefficient frames cs (M, k, k) into pair_out (M, P), split_out (M, k - 1).

    Pair (ia[p], ib[p]): the angle between those columns; split j: the smallest principal angle
    between the leading j and trailing k - j columns, atan2(s_min, c_max) of the blocks of
    Q_rev^T Q (as :func:`analysis.clv.split_angles`; accurate near 0), with c_max from the
    orthogonality of Q_rev^T Q.
    """
    M, k = cs.shape[0], cs.shape[1]
    rev = np.empty((k, k))
    for r in range(M):
        G = cs[r]
        for p in range(ia.shape[0]):
            a, b = ia[p], ib[p]
            na = 0.0
            nb = 0.0
            d = 0.0
            for i in range(k):
                na += G[i, a] * G[i, a]
                nb += G[i, b] * G[i, b]
                d += G[i, a] * G[i, b]
            na = math.sqrt(na)
            nb = math.sqrt(nb)
            d /= na * nb
            e = 0.0
            for i in range(k):
                z = G[i, a] / na - d * G[i, b] / nb
                e += z * z
            pair_out[r, p] = math.atan2(math.sqrt(e), abs(d))
        for i in range(k):
            for j in range(k):
                rev[i, j] = G[i, k - 1 - j]
        Q = _householder_qr(np.ascontiguousarray(G))[0]
        Qr = _householder_qr(rev)[0]
        X = Qr.T @ Q
        for j in range(1, k):
            smin = _singular_extreme(X[k - j:, :j].copy(), True)
            # X is orthogonal, so sb^T sb + cb^T cb = I: the largest cosine pairs with the smallest
            # sine (exact near 0, where it matters; ~1e-8 absolute only where the angle is ~pi/2)
            cmax = math.sqrt(max(0.0, 1.0 - smin * smin))
            split_out[r, j - 1] = math.atan2(smin, cmax)


@numba.njit(cache=True, error_model="numpy")
def _singular_extreme(A, smallest):  # pragma: no cover (compiled)
    """The smallest (or largest) singular value of the small matrix A (r, c), by one-sided Jacobi.

    Columns are rotated in pairs until mutually orthogonal (to relative round-off, so small singular
    values keep their relative accuracy); the singular values are then the column norms. A is
    overwritten.
    """
    r, c = A.shape
    for _sweep in range(30):
        off = 0.0
        for p in range(c - 1):
            for q in range(p + 1, c):
                alpha = 0.0
                beta = 0.0
                gamma = 0.0
                for i in range(r):
                    alpha += A[i, p] * A[i, p]
                    beta += A[i, q] * A[i, q]
                    gamma += A[i, p] * A[i, q]
                if gamma == 0.0 or alpha == 0.0 or beta == 0.0 \
                        or abs(gamma) <= 1e-15 * math.sqrt(alpha * beta):
                    continue
                off = max(off, abs(gamma) / math.sqrt(alpha * beta))
                zeta = (beta - alpha) / (2.0 * gamma)
                if abs(zeta) > 1e150:  # a tiny rotation: t = 1 / (2 zeta) without overflow
                    t = 0.5 / zeta
                else:
                    t = math.copysign(1.0, zeta) / (abs(zeta) + math.sqrt(1.0 + zeta * zeta))
                cs = 1.0 / math.sqrt(1.0 + t * t)
                sn = cs * t
                for i in range(r):
                    ap = A[i, p]
                    aq = A[i, q]
                    A[i, p] = cs * ap - sn * aq
                    A[i, q] = sn * ap + cs * aq
        if off <= 1e-15:
            break
    best = math.inf if smallest else 0.0
    for q in range(c):
        nrm = 0.0
        for i in range(r):
            nrm += A[i, q] * A[i, q]
        nrm = math.sqrt(nrm)
        best = min(best, nrm) if smallest else max(best, nrm)
    if smallest and r < c:  # a wide block has c - r zero singular values
        return 0.0
    return best


