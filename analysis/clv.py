"""Covariant Lyapunov vectors by Ginelli's method, with the angles between every pair of Oseledets subspaces.

Forward: Benettin's QR, ``A_k Q_k = Q_{k+1} R_k``. Backward: an upper-triangular ``c`` iterated as
``c_k = R_k^{-1} c_{k+1}`` (columns normalised) converges to the CLV coefficients, ``Gamma_k = Q_k c_k``.
Memory is bounded the same way as in :mod:`analysis.angles` (both use the loop of
:mod:`analysis.backward`): the state and the frame ``Q`` are stored every ``C`` intervals
(``ceil(K/C) (n + q m)`` floats) and one segment's ``Q_k, R_k`` are recomputed
(``C (q m + m^2)`` floats); the recomputation repeats exactly the forward calls, so the frames are
bitwise the same. Degenerate exponents (e.g. two non-physical zeros) make the backward iteration
converge slowly (algebraically); their subspace is then better read as the sum of those directions.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from typing import Any

import numba
import numpy as np

from analysis.angles import angle_statistics
from analysis.backward import checkpointed_passes, optimal_checkpoint, plan_intervals
from analysis.fast import FAST_CHECKPOINT, clv_angles, clv_backward, fast_qr, log_diagonal, run_qr
from analysis.system import System, check_system, settle
from analysis.tangent import (
    TangentMap,
    check_duration,
    check_interval,
    qr_positive,
    random_frame,
)


def vector_angle(a: np.ndarray, b: np.ndarray) -> float:
    """Angle in [0, pi/2] between the lines spanned by vectors ``a`` and ``b`` (accurate near 0)."""
    a = a / np.linalg.norm(a)
    b = b / np.linalg.norm(b)
    d = float(a @ b)
    return math.atan2(float(np.linalg.norm(a - d * b)), abs(d))


def subspace_angle(U: np.ndarray, W: np.ndarray) -> float:
    """Smallest principal angle in [0, pi/2] between ``span(U)`` and ``span(W)`` (columns; accurate near 0)."""
    Qu = np.linalg.qr(U)[0]
    Qw = np.linalg.qr(W)[0]
    P = Qu - Qw @ (Qw.T @ Qu)  # the part of span(U) normal to span(W)
    s = np.linalg.svd(P, compute_uv=False)
    c = np.linalg.svd(Qw.T @ Qu, compute_uv=False)
    return math.atan2(float(s.min()), float(c.max()))


@numba.njit(cache=True)
def _backsolve_normalise(R, c):  # pragma: no cover (compiled)
    """``R^{-1} c`` for upper-triangular R (m, m) and c (m, m), columns scaled to unit norm."""
    m = R.shape[0]
    out = np.zeros_like(c)
    for col in range(c.shape[1]):
        for i in range(m - 1, -1, -1):
            s = c[i, col]
            for j in range(i + 1, m):
                s -= R[i, j] * out[j, col]
            out[i, col] = s / R[i, i]
        nrm = 0.0
        for i in range(m):
            nrm += out[i, col] * out[i, col]
        nrm = math.sqrt(nrm)
        for i in range(m):
            out[i, col] /= nrm
    return out


def split_angles(G: np.ndarray) -> np.ndarray:
    """Smallest principal angles between ``span(G[:, :j])`` and ``span(G[:, j:])``, j = 1..m-1; shape ``(m-1,)``.

    ``G`` (q, m) holds the vectors as columns. The QR factors of ``G`` and of ``G`` with its columns
    reversed give orthonormal bases of every leading and trailing block at once; for q = m the sines
    are the singular values of a block of ``Q_rev^T Q`` (accurate near 0).
    """
    q, m = G.shape
    out = np.empty(m - 1)
    if m < q:
        for j in range(1, m):
            out[j - 1] = subspace_angle(G[:, :j], G[:, j:])
        return out
    Q = qr_positive(G)[0]
    Qr = qr_positive(G[:, ::-1])[0]
    X = Qr.T @ Q  # X[a, b] = (trailing basis a) . (leading basis b)
    for j in range(1, m):
        sb = X[m - j:, :j]  # normal part of span(G[:, :j]) w.r.t. span(G[:, j:]) = span(Qr[:, :m-j])
        cb = X[: m - j, :j]
        smin = np.linalg.svd(sb, compute_uv=False).min() if j > 1 else float(np.linalg.norm(sb))
        cmax = (np.linalg.svd(cb, compute_uv=False).max() if (j > 1 and m - j > 1)
                else float(np.linalg.norm(cb, 2)))
        out[j - 1] = math.atan2(float(smin), float(cmax))
    return out


@dataclasses.dataclass
class CLVResult:
    """Covariant Lyapunov vectors along one orbit and the angles between their subspaces.

    Attributes
    ----------
    t : (M,) times. exponents : (m,) Lyapunov exponents from the forward QR over the recorded span.
    pairs : list of (i, j), i < j, 0-based; pair_angles : (M, len(pairs)) angle between CLV i and CLV j.
    split_angles : (M, m - 1) column j-1: smallest principal angle between span(CLV 1..j) and
        span(CLV j+1..m); column 0 is the angle of the forward/adjoint method when m = q.
    vectors : (M, q, m) CLVs in the coordinates of the chosen space (only with ``store_vectors``).
    physical, checkpoint, memory_floats, dt, every, T, wall_s : as in :class:`AngleResult`.
    """

    t: np.ndarray
    exponents: np.ndarray
    pairs: list[tuple[int, int]]
    pair_angles: np.ndarray
    split_angles: np.ndarray
    vectors: np.ndarray | None
    physical: bool
    checkpoint: int
    memory_floats: int
    dt: float
    every: int
    T: float
    wall_s: float
    system: str
    params: dict[str, Any]

    def pair_statistics(self) -> dict[tuple[int, int], dict[str, float]]:
        """:func:`angle_statistics` of every pair's angle."""
        return {p: angle_statistics(self.pair_angles[:, c]) for c, p in enumerate(self.pairs)}

    def split_statistics(self) -> list[dict[str, float]]:
        """:func:`angle_statistics` of every split angle (E_1..j vs E_j+1..m), j = 1..m-1."""
        return [angle_statistics(self.split_angles[:, c]) for c in range(self.split_angles.shape[1])]


def covariant_lyapunov_vectors(
    system: System,
    x0: np.ndarray | None = None,
    *,
    dt: float,
    T: float,
    every: int = 10,
    k: int | None = None,
    transient: float = 0.0,
    forward_transient: float | None = None,
    backward_transient: float | None = None,
    physical: bool = True,
    checkpoint: int | None = None,
    store_vectors: bool = False,
    t0: float = 0.0,
    seed: int | None = 0,
    progress: Callable[[int, int], None] | None = None,
) -> CLVResult:
    """Ginelli's covariant Lyapunov vectors ``1..k`` along one orbit and the angles between them.

    Parameters are those of :func:`analysis.angles.hyperbolicity_angles`, plus ``k`` (number of
    vectors; default all q of the chosen space) and ``store_vectors`` (keep the (M, q, k) vectors).

    A system with the compiled loop ``tangent_qr`` (and ``store_vectors`` False) runs the forward
    QR and the replays through it and the backward pass compiled (:mod:`analysis.fast`); the
    angles are computed from the coefficients ``c_k`` (``Q_k`` is an isometry): the same numbers as
    the generic loop to round-off.
    """
    system = check_system(system)
    Kf, Km, Kb = plan_intervals(dt, every, T, forward_transient, backward_transient)
    transient = check_duration("transient", transient)
    K = Kf + Km + Kb
    tm = TangentMap(system, physical=physical)
    q, n = tm.q, system.dim
    m = q if k is None else k
    if not (isinstance(m, (int, np.integer)) and 2 <= m <= q):
        raise ValueError(f"k (number of CLVs) must be an int in 2..{q}, got {k!r}")
    m = int(m)
    if checkpoint is None:
        C = optimal_checkpoint(K, n + q * m, q * m + m * m)
        if fast_qr(system, store_vectors=store_vectors) is not None:  # fewer, longer compiled calls
            C = min(K, max(C, FAST_CHECKPOINT))
    else:
        C = min(check_interval("checkpoint", checkpoint), K)
    tau = dt * every
    t_start = time.perf_counter()
    rng = np.random.default_rng(seed)
    x, t, _ = settle(system, x0, seed, t0, transient, dt)
    t_orbit = t

    Q = random_frame(q, m, rng)
    c = np.triu(rng.standard_normal((m, m)))
    c[np.diag_indices(m)] = np.abs(np.diag(c)) + 1.0
    c /= np.linalg.norm(c, axis=0)
    logsum = np.zeros(m)
    pairs = [(i, j) for i in range(m) for j in range(i + 1, m)]
    ia = np.array([a for a, _ in pairs])
    ib = np.array([b for _, b in pairs])
    pair_angles = np.empty((Km, len(pairs)))
    split = np.empty((Km, m - 1))
    fn = fast_qr(system, store_vectors=store_vectors)
    if fn is not None:
        exps = _fast_clv(fn, tm, x, t_orbit, Q, c, dt=dt, every=every, Kf=Kf, Km=Km, K=K, C=C, ia=ia,
                         ib=ib, pair_angles=pair_angles, split=split, progress=progress)
        ncp = (K + C - 1) // C
        return CLVResult(
            t=t_orbit + (Kf + np.arange(Km)) * tau, exponents=exps, pairs=pairs,
            pair_angles=pair_angles, split_angles=split, vectors=None, physical=tm.physical,
            checkpoint=C, memory_floats=int(ncp * (n + n * m) + C * (2 * m * m + 1)
                                            + Km * (len(pairs) + m)),
            dt=float(dt), every=int(every), T=Km * tau, wall_s=time.perf_counter() - t_start,
            system=getattr(system, "name", "?"), params=dict(getattr(system, "params", {})))
    vecs = np.empty((Km, q, m)) if store_vectors else None
    Qs_buf = np.empty((C, q, m))  # one segment's frames Q_k
    Rs_buf = np.empty((C, m, m))  # and triangles R_k

    def forward(kk, x, t, Q, B):  # Benettin's QR
        nonlocal logsum
        x, W, B = tm.advance(x, t, dt, every, Q, B)
        Q, R = qr_positive(W)
        if Kf <= kk < Kf + Km:
            logsum += np.log(np.abs(np.diag(R)))
        return x, Q, B

    def replay(i, x, t, Q, B):  # the same calls again, keeping Q_k and R_k
        Qs_buf[i] = Q
        x, W, B = tm.advance(x, t, dt, every, Q, B)
        Q, Rs_buf[i] = qr_positive(W)
        return x, Q, B

    def backward(i, kk):  # c_k = R_k^{-1} c_{k+1}; the CLVs Gamma_k = Q_k c_k
        nonlocal c
        c = _backsolve_normalise(Rs_buf[i], c)
        if Kf <= kk < Kf + Km:
            G = Qs_buf[i] @ c
            G /= np.linalg.norm(G, axis=0)
            r = kk - Kf
            d = np.einsum("ij,ij->j", G[:, ia], G[:, ib])
            pair_angles[r] = np.arctan2(np.linalg.norm(G[:, ia] - d * G[:, ib], axis=0), np.abs(d))
            split[r] = split_angles(G)
            if vecs is not None:
                vecs[r] = G

    ncp = checkpointed_passes(tm, x, Q, t_orbit=t_orbit, tau=tau, K=K, C=C, Kf=Kf, forward=forward,
                              replay=replay, backward=backward, progress=progress)
    mem = ncp * (n + q * m) + C * (q * m + m * m) + Km * (len(pairs) + m)
    if vecs is not None:
        mem += vecs.size
    return CLVResult(
        t=t_orbit + (Kf + np.arange(Km)) * tau, exponents=logsum / (Km * tau), pairs=pairs,
        pair_angles=pair_angles, split_angles=split, vectors=vecs, physical=tm.physical,
        checkpoint=C, memory_floats=int(mem), dt=float(dt), every=int(every), T=Km * tau,
        wall_s=time.perf_counter() - t_start, system=getattr(system, "name", "?"),
        params=dict(getattr(system, "params", {})),
    )


def _fast_clv(fn, tm: TangentMap, x: np.ndarray, t_orbit: float, Q: np.ndarray, c: np.ndarray, *,
              dt: float, every: int, Kf: int, Km: int, K: int, C: int, ia: np.ndarray, ib: np.ndarray,
              pair_angles: np.ndarray, split: np.ndarray, progress) -> np.ndarray:
    """The passes of :func:`covariant_lyapunov_vectors` through ``tangent_qr``; fills the angle arrays, returns the exponents."""
    tau = dt * every
    phys = tm.physical
    m = Q.shape[1]
    ncp = (K + C - 1) // C
    total_work = K + (K - (Kf // C) * C)
    work = 0
    B = tm.basis(x)
    V = Q if B is None else B @ Q
    cp_x = np.empty((ncp, x.shape[0]))
    cp_V = np.empty((ncp, *V.shape))
    logsum = np.zeros(m)
    for j in range(ncp):  # forward: Benettin's QR, the state and frame at every checkpoint
        k0, mm = j * C, min(C, K - j * C)
        cp_x[j], cp_V[j] = x, V
        x, V, R, _d = run_qr(fn, x, t_orbit + k0 * tau, dt, every, mm, V, phys)
        lo, hi = max(Kf, k0), min(Kf + Km, k0 + mm)
        if hi > lo:
            logsum += log_diagonal(R[lo - k0:hi - k0]).sum(axis=0)
        work += mm
        if progress is not None:
            progress(work, total_work)
    for j in range(ncp - 1, -1, -1):  # backward: the same calls again, then c_k = R_k^-1 c_k+1
        k0, mm = j * C, min(C, K - j * C)
        if k0 + mm <= Kf:
            break
        _x, _V, R, _d = run_qr(fn, cp_x[j], t_orbit + k0 * tau, dt, every, mm, cp_V[j], phys)
        cs = np.empty((mm, m, m))
        c = clv_backward(R, c, cs)
        lo, hi = max(Kf, k0), min(Kf + Km, k0 + mm)
        if hi > lo:
            clv_angles(cs[lo - k0:hi - k0], ia, ib, pair_angles[lo - Kf:hi - Kf], split[lo - Kf:hi - Kf])
        work += mm
        if progress is not None:
            progress(work, total_work)
    if progress is not None:
        progress(total_work, total_work)
    return logsum / (Km * tau)
