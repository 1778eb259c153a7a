"""Angle criterion of hyperbolicity: forward unstable vector and backward adjoint vector on a checkpointed orbit.

Memory: the reference orbit is stored only at checkpoints, every ``C`` intervals, and each segment
between two checkpoints is recomputed during the backward pass. With ``K`` intervals, state
dimension ``n`` and coordinate dimension ``q`` (p physical or n full) the method holds
``ceil(K/C) (n + q + 1)`` floats of checkpoints, ``C (q^2 + q)`` floats of one segment's matrices
and forward vectors, and one float per recorded angle (plus its time). The default
``C = sqrt(K (n + q + 1) / (q^2 + q))`` minimises the first two, O(sqrt(K)) in all. The price is
the recomputation: the forward pass carries 1 tangent column, the backward pass q columns, so
the total cost is that of (q + 1) tangent columns over the orbit (storing every matrix instead
would cost q columns and K q^2 floats).
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from analysis.backward import checkpointed_passes, optimal_checkpoint, plan_intervals
from analysis.fast import FAST_CHECKPOINT, adjoint_backward, complete_frame, fast_qr, run_qr
from analysis.system import System, check_system, settle
from analysis.tangent import TangentMap, check_duration, check_interval

STAT_KEYS = ("phi_min", "phi_q001", "phi_q01", "phi_median", "phi_mean", "n")


def angle_statistics(phi: np.ndarray) -> dict[str, float]:
    """Minimum, 0.1 % and 1 % quantiles, median, mean (radians) and count of the angles ``phi`` (m,)."""
    phi = np.asarray(phi, dtype=float).ravel()
    if phi.size == 0:
        raise ValueError("phi is empty: no angles were recorded (increase T or lower every)")
    return {
        "phi_min": float(phi.min()),
        "phi_q001": float(np.quantile(phi, 0.001)),
        "phi_q01": float(np.quantile(phi, 0.01)),
        "phi_median": float(np.median(phi)),
        "phi_mean": float(phi.mean()),
        "n": int(phi.size),
    }


def angle_histogram(phi: np.ndarray, bins: int = 100, *, degrees: bool = False
                    ) -> tuple[np.ndarray, np.ndarray]:
    """Probability density of ``phi`` on ``[0, pi/2]`` (or ``[0, 90]`` degrees): ``(density (bins,), edges (bins+1,))``."""
    phi = np.asarray(phi, dtype=float)
    top = 90.0 if degrees else math.pi / 2
    return np.histogram(np.degrees(phi) if degrees else phi, bins=bins, range=(0.0, top), density=True)


def default_checkpoint(K: int, n: int, q: int) -> int:
    """Intervals per checkpoint segment minimising the memory of ``K`` intervals (see the module docstring)."""
    return optimal_checkpoint(K, n + q + 1, q * q + q)


#: Fewer e-folds of alignment than this (:attr:`AngleResult.alignment_efolds`) leave the angles
#: near the ends unconverged (the CLI warns).
ALIGN_EFOLDS_MIN = 4.0

@dataclasses.dataclass
class AngleResult:
    """Angles ``phi = pi/2 - beta`` between the unstable direction and the stable+neutral subspace.

    Attributes
    ----------
    t : (m,) times of the angles. phi : (m,) angles in radians, in [0, pi/2].
    stats : :func:`angle_statistics` of ``phi``. physical : True if computed in the physical
    tangent space (p x p maps ``A_k = B_{k+1}^T M_k B_k``), False in the full n-space.
    lambda1_forward, lambda1_adjoint : growth rates of the forward and the adjoint vector
        (both estimate the largest exponent; a check that both have converged).
    checkpoint : intervals per segment; n_checkpoints; memory_floats : floats held at the peak
        (checkpoints + one segment + angles). dt, every, T : step, steps per interval, time spanned
        by the angles; forward_transient, backward_transient : alignment times not recorded.
    wall_s : wall-clock seconds.
    """

    t: np.ndarray
    phi: np.ndarray
    stats: dict[str, float]
    physical: bool
    lambda1_forward: float
    lambda1_adjoint: float
    checkpoint: int
    n_checkpoints: int
    memory_floats: int
    dt: float
    every: int
    T: float
    forward_transient: float
    backward_transient: float
    wall_s: float
    system: str
    params: dict[str, Any]

    @property
    def alignment_efolds(self) -> float:
        """lambda1_forward x the shorter alignment time: e-folds by which the vectors converged.

        The forward vector converges onto the unstable direction at the rate of the gap below
        lambda1, the adjoint likewise at the far end; for a flow (lambda2 = 0) the gap is lambda1
        itself, so below about 4 e-folds the angles near the ends are not converged and the
        smallest one tends to come out too small (MuJoCo twin, law (15), mu = 0.12, T = 20:
        0.006 rad with 2 time units of alignment, 0.26 with 40).
        """
        return float(self.lambda1_forward * min(self.forward_transient, self.backward_transient))

    def histogram(self, bins: int = 100, *, degrees: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """See :func:`angle_histogram`."""
        return angle_histogram(self.phi, bins, degrees=degrees)

    def summary(self) -> dict[str, Any]:
        """The JSON fields of ``linkage angles --json`` (plus a few extras)."""
        return {**self.stats, "physical": self.physical, "T": self.T, "dt": self.dt,
                "every": self.every, "lambda1_forward": self.lambda1_forward,
                "lambda1_adjoint": self.lambda1_adjoint, "alignment_efolds": self.alignment_efolds,
                "forward_transient": self.forward_transient,
                "backward_transient": self.backward_transient, "checkpoint": self.checkpoint,
                "memory_bytes": 8 * self.memory_floats, "wall_s": self.wall_s,
                "system": self.system, "params": self.params}


def hyperbolicity_angles(
    system: System,
    x0: np.ndarray | None = None,
    *,
    dt: float,
    T: float,
    every: int = 10,
    transient: float = 0.0,
    forward_transient: float | None = None,
    backward_transient: float | None = None,
    physical: bool = True,
    checkpoint: int | None = None,
    t0: float = 0.0,
    seed: int | None = 0,
    progress: Callable[[int, int], None] | None = None,
) -> AngleResult:
    """Angles between the unstable direction and the stable+neutral subspace along one orbit.

    The forward vector ``v_{k+1} ~ A_k v_k`` converges to the most unstable direction; the adjoint
    vector ``u_k ~ A_k^T u_{k+1}``, iterated backwards along the same orbit (the discrete form of
    ``du/dt = -F'(x)^T u`` in reverse time), converges to the normal of the sum of all other
    Oseledets subspaces. With ``beta`` the angle between them, ``phi = pi/2 - beta = arcsin|v.u|``.

    Parameters
    ----------
    dt : step. every : steps per interval (one matrix ``A_k``, one angle). T : time spanned by the
    recorded angles. transient : state-only time first. forward_transient / backward_transient :
    alignment of v at the start and of u at the end, not recorded (default ``min(0.1 T, 100)``
    each). physical : physical tangent space (p x p maps) or the full n-space. checkpoint :
    intervals per recomputed segment (default: memory-optimal, see the module docstring, and
    at least 1024 on the fast path; ``K`` stores everything). seed : initial state and the random initial vectors.

    A system with the compiled loop ``tangent_qr`` runs both passes through it
    (:mod:`analysis.fast`): the forward vector as a one-column frame, each replayed segment as a
    full frame led by the stored forward vector, the adjoint as frame coordinates iterated by the
    segment's triangles; the same angles as the generic loop to round-off.
    """
    system = check_system(system)
    Kf, Km, Kb = plan_intervals(dt, every, T, forward_transient, backward_transient)
    transient = check_duration("transient", transient)
    K = Kf + Km + Kb
    tm = TangentMap(system, physical=physical)
    q, n = tm.q, system.dim
    C = default_checkpoint(K, n, q) if checkpoint is None else check_interval("checkpoint", checkpoint)
    if checkpoint is None and fast_qr(system) is not None:  # fewer, longer compiled calls
        C = max(C, FAST_CHECKPOINT)
    C = min(C, K)
    tau = dt * every
    t_start = time.perf_counter()
    rng = np.random.default_rng(seed)

    x, t, _ = settle(system, x0, seed, t0, transient, dt)
    t_orbit = t
    v = rng.standard_normal(q)
    v /= np.linalg.norm(v)
    u = rng.standard_normal(q)
    u /= np.linalg.norm(u)
    fn = fast_qr(system)
    if fn is not None:
        return _fast_angles(fn, system, tm, x, t_orbit, v, u, dt=dt, every=every, Kf=Kf, Km=Km, Kb=Kb,
                            C=C, progress=progress, t_start=t_start)
    phi = np.empty(Km)
    A = np.empty((C, q, q))  # one segment's matrices A_k
    V = np.empty((C, q))     # and forward vectors v_k
    logf = logb = 0.0

    def forward(k, x, t, v, B):  # one tangent column
        nonlocal logf
        x, w, B = tm.advance(x, t, dt, every, v[:, None], B)
        nv = float(np.linalg.norm(w))
        if Kf <= k < Kf + Km:
            logf += math.log(nv)
        return x, w[:, 0] / nv, B

    def replay(i, x, t, v, B):  # the segment's matrices (q columns) and forward vectors
        V[i] = v
        x, A[i], B = tm.matrix(x, t, dt, every, B)
        w = A[i] @ v
        return x, w / np.linalg.norm(w), B

    def backward(i, k):  # the adjoint vector, backwards
        nonlocal u, logb
        w = A[i].T @ u
        nu = float(np.linalg.norm(w))
        u = w / nu
        if Kf <= k < Kf + Km:
            logb += math.log(nu)
            phi[k - Kf] = math.asin(min(1.0, abs(float(V[i] @ u))))

    ncp = checkpointed_passes(tm, x, v, t_orbit=t_orbit, tau=tau, K=K, C=C, Kf=Kf, forward=forward,
                              replay=replay, backward=backward, progress=progress)
    t_phi = t_orbit + (Kf + np.arange(Km)) * tau
    mem = ncp * (n + q + 1) + C * (q * q + q) + 2 * Km
    return AngleResult(
        t=t_phi, phi=phi, stats=angle_statistics(phi), physical=tm.physical,
        lambda1_forward=logf / (Km * tau), lambda1_adjoint=logb / (Km * tau), checkpoint=C,
        n_checkpoints=ncp, memory_floats=int(mem), dt=float(dt), every=int(every), T=Km * tau,
        forward_transient=Kf * tau, backward_transient=Kb * tau,
        wall_s=time.perf_counter() - t_start, system=getattr(system, "name", "?"),
        params=dict(getattr(system, "params", {})),
    )


def _fast_angles(fn, system: System, tm: TangentMap, x: np.ndarray, t_orbit: float, v: np.ndarray,
                 u: np.ndarray, *, dt: float, every: int, Kf: int, Km: int, Kb: int, C: int, progress,
                 t_start: float) -> AngleResult:
    """:func:`hyperbolicity_angles` through the system's compiled ``tangent_qr`` (state coordinates)."""
    K = Kf + Km + Kb
    q, n = tm.q, system.dim
    tau = dt * every
    phys = tm.physical
    ncp = (K + C - 1) // C
    total_work = K + (K - (Kf // C) * C)
    work = 0
    cp_x = np.empty((ncp, n))
    cp_v = np.empty((ncp, n))
    B = tm.basis(x)
    vs = (v if B is None else B @ v)[:, None]
    logf = 0.0
    for j in range(ncp):  # forward: the unstable vector, one column, a checkpoint per segment
        k0, m = j * C, min(C, K - j * C)
        cp_x[j], cp_v[j] = x, vs[:, 0]
        x, vs, R, _d = run_qr(fn, x, t_orbit + k0 * tau, dt, every, m, vs, phys)
        lo, hi = max(Kf, k0), min(Kf + Km, k0 + m)
        if hi > lo:
            logf += float(np.log(R[lo - k0:hi - k0, 0, 0]).sum())
        work += m
        if progress is not None:
            progress(work, total_work)
    B = tm.basis(x)
    u_state = u if B is None else B @ u  # the adjoint at the end, in state coordinates
    phi = np.empty(Km)
    logb = 0.0
    for j in range(ncp - 1, -1, -1):  # backward, newest segment first
        k0, m = j * C, min(C, K - j * C)
        if k0 + m <= Kf:
            break
        xs = cp_x[j]
        Bs = tm.basis(xs)
        cv = cp_v[j] if Bs is None else Bs.T @ cp_v[j]
        F0 = complete_frame(cv / np.linalg.norm(cv))
        F0 = F0 if Bs is None else Bs @ F0
        _x, F1, R, _d = run_qr(fn, xs, t_orbit + k0 * tau, dt, every, m, F0, phys)
        a, ph, lg = adjoint_backward(R, F1.T @ u_state)
        u_state = F0 @ a
        lo, hi = max(Kf, k0), min(Kf + Km, k0 + m)
        if hi > lo:
            phi[lo - Kf:hi - Kf] = ph[lo - k0:hi - k0]
            logb += float(lg[lo - k0:hi - k0].sum())
        work += m
        if progress is not None:
            progress(work, total_work)
    if progress is not None:
        progress(total_work, total_work)
    mem = ncp * (2 * n) + C * (q * q + 2) + 2 * Km
    return AngleResult(
        t=t_orbit + (Kf + np.arange(Km)) * tau, phi=phi, stats=angle_statistics(phi), physical=phys,
        lambda1_forward=logf / (Km * tau), lambda1_adjoint=logb / (Km * tau), checkpoint=C,
        n_checkpoints=ncp, memory_floats=int(mem), dt=float(dt), every=int(every), T=Km * tau,
        forward_transient=Kf * tau, backward_transient=Kb * tau,
        wall_s=time.perf_counter() - t_start, system=getattr(system, "name", "?"),
        params=dict(getattr(system, "params", {})),
    )
