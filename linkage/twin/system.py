"""The MuJoCo twin as an analysis.System in disk coordinates x = (theta1..3, theta_dot1..3) (6,) radians, rad/time, p = 4."""

from __future__ import annotations

import collections
import math
import threading

import numpy as np

from linkage.reduced import checks
from linkage.twin import state as st
from linkage.twin.base import FD_SEGMENT, TWO_PI, _float_array, _TwinBase  # noqa: F401
from linkage.twin.builder import TwinParams
from linkage.twin.engine import (  # noqa: F401
    _FIX,
    _WARN_CAUSE,
    CHUNK,
    TwinInstabilityError,
    _Engine,
)
from linkage.twin.full import FULL_ORDER, TwinFullSystem  # noqa: F401

# TWO_PI, _FIX, _WARN_CAUSE, CHUNK, _Engine, TwinInstabilityError, FULL_ORDER and TwinFullSystem are
# imported for callers of linkage.twin.system: the names this module had before its split.

# --------------------------------------------------------------------------- residual ledger


_MASK = (1 << 64) - 1


def _row_hash1(x: np.ndarray) -> int:
    """:func:`_row_hash` of one row, in Python integers (the per-call path)."""
    h = 0xCBF29CE484222325
    for u in np.ascontiguousarray(x, dtype=np.float64).view(np.uint64).tolist():
        h ^= u
        h = (h * 0x100000001B3) & _MASK
        h ^= h >> 29
    return h


def _row_hash(X: np.ndarray) -> np.ndarray:
    """64-bit FNV-style hashes (m,) of the exact bytes of the rows of X (m, n) float64."""
    if X.shape[0] == 1:
        return np.array([_row_hash1(X[0])], dtype=np.uint64)
    u = np.ascontiguousarray(X, dtype=np.float64).view(np.uint64).reshape(X.shape[0], -1)
    h = np.full(X.shape[0], 0xCBF29CE484222325, dtype=np.uint64)
    prime = np.uint64(0x100000001B3)
    s29 = np.uint64(29)
    for j in range(u.shape[1]):
        h ^= u[:, j]
        h *= prime
        h ^= h >> s29
    return h


class _Ledger:
    """Closure gaps of the states the twin produced, looked up by the exact bytes of a state.

    Bounded: at most ``capacity`` entries (16 bytes each); the oldest are dropped first.
    """

    def __init__(self, capacity: int):
        self.capacity = int(capacity)
        self._keys: collections.deque[np.ndarray] = collections.deque()
        self._vals: collections.deque[np.ndarray] = collections.deque()
        self._n = 0
        self._index: tuple[np.ndarray, np.ndarray] | None = None

    def add(self, X: np.ndarray, gaps: np.ndarray) -> None:
        if self.capacity <= 0:
            return
        self._keys.append(_row_hash(np.atleast_2d(X)))
        self._vals.append(np.atleast_1d(np.asarray(gaps, dtype=float)).copy())
        self._n += self._vals[-1].size
        while self._n > self.capacity and len(self._keys) > 1:
            self._n -= self._vals.popleft().size
            self._keys.popleft()
        self._index = None

    def lookup(self, X: np.ndarray) -> np.ndarray:
        """Gaps (m,) of the rows of X; NaN for rows the twin did not produce."""
        out = np.full(X.shape[0], np.nan)
        if not self._keys:
            return out
        if self._index is None:
            keys = np.concatenate(list(self._keys))
            vals = np.concatenate(list(self._vals))
            order = np.argsort(keys, kind="stable")
            self._index = (keys[order], vals[order])
        keys, vals = self._index
        h = _row_hash(X)
        i = np.clip(np.searchsorted(keys, h), 0, keys.size - 1)
        hit = keys[i] == h
        out[hit] = vals[i[hit]]
        return out



#: Shortest stretch (engine steps) a call of the tangent map is cut into: each call of at least twice
#: this is cut into two or more stretches (at most FD_SEGMENT each), so that 2 threads can start the
#: second stretch's runs while the first one's perturbed runs finish (TwinSystem._pipeline).
MIN_STRETCH = 40


def segment_lengths(total: int) -> list[int]:
    """Engine steps of the stretches a tangent-map call of ``total`` engine steps is cut into.

    ``ceil(total / FD_SEGMENT)`` stretches, and at least 2 if ``total >= 2 * MIN_STRETCH``; as equal
    as whole steps allow (the first ones one step longer). The cut depends on ``total`` alone, never
    on the threads, so the numbers do not either.
    """
    n = max(1, math.ceil(total / FD_SEGMENT))
    if total >= 2 * MIN_STRETCH:
        n = max(n, 2)
    base, extra = divmod(total, n)
    return [base + (1 if i < extra else 0) for i in range(n)]


def schedule(lengths: list[int], runs: list[int], threads: int) -> list[list[tuple[int, int]]]:
    """Which thread runs what, in order: ``lists[i]`` of (stretch s, run j; j = -1 the nominal).

    List scheduling of the runs of all stretches (``runs[s]`` of ``lengths[s]`` engine steps each,
    the nominal one of them): the nominal runs first, then the perturbed ones stretch by stretch;
    each goes to the thread where it can start earliest, a stretch's runs not before the nominal
    run of the stretch before has ended. Every thread's list is in the order of its start times,
    so no thread waits for a run placed after its own.
    """
    order = [(s, -1) for s in range(len(lengths))]
    order += [(s, j) for s in range(len(lengths)) for j in range(runs[s] - 1)]
    free = [0.0] * max(1, int(threads))
    nominal_end: dict[int, float] = {}
    lists: list[list[tuple[int, int]]] = [[] for _ in free]
    for s, j in order:
        ready = 0.0 if s == 0 else nominal_end[s - 1]
        i = min(range(len(free)), key=lambda i: (max(free[i], ready), i))
        end = max(free[i], ready) + lengths[s]
        free[i] = end
        lists[i].append((s, j))
        if j < 0:
            nominal_end[s] = end
    return lists


class TwinSystem(_TwinBase):
    """The twin in the disk coordinates x = (theta1..3, theta_dot1..3) (n = 6, p = 4).

    ``advance`` keeps the engine's full state (rod joints and the soft-constraint state) between
    calls that continue a trajectory: a state x that this system returned is continued from the
    engine state that produced it (an LRU of ``cache_size`` states, keyed by the exact bytes of x).
    Any other x is lifted to a consistent engine state (rods placed exactly, constraints and their
    rates zero to round-off) after projecting it onto the closure surface if it is near it
    (|F| / R <= ``input_tol``, default 1e-6, and |dF/dt| / R <= ``rate_tol``, default 1e-5 per
    time unit: the twin's own states are within both); farther states are refused. Step: ``dt``
    must be an integer multiple of the engine timestep.
    """

    dim = 6

    def __init__(self, p: TwinParams, *, cache_size: int = 4096, ledger_size: int = 2 ** 21, **kw):
        super().__init__(p, **kw)
        self.cache_size = checks.integer("cache_size", cache_size)
        self._cache: collections.OrderedDict[bytes, tuple[np.ndarray, np.ndarray, np.ndarray | None]] = \
            collections.OrderedDict()
        self._ledger = _Ledger(checks.integer("ledger_size", ledger_size))
        self._basis_memo: tuple[bytes, np.ndarray] | None = None

    # ---------------------------------------------------------------- state handling

    def project(self, x) -> np.ndarray:
        """X (6,) moved onto the closure surface (theta by Newton along grad F, then omega projected)."""
        a = _float_array(x, (6,), "x")
        return st.project_state(a, self.p.r, self.p.R)

    def full_state(self, x) -> tuple[np.ndarray, np.ndarray]:
        """The engine's (qpos (6,), qvel (6,)) for disk state x (the cached one, else the consistent lift)."""
        q, v, _w = self._entry(x)
        return q.copy(), v.copy()

    def _entry(self, x) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        a = _float_array(x, (6,), "x")
        key = a.tobytes()
        hit = self._cache.get(key)
        if hit is not None:
            self._cache.move_to_end(key)
            return hit
        dF, rate = st.surface_defect(a, self.p.r, self.p.R)
        if dF > self.input_tol or rate > self.rate_tol:
            raise ValueError(
                f"x is off the closure surface of the twin (|F|/R = {dF:.3g} with input_tol = "
                f"{self.input_tol:g}, |dF/dt|/R = {rate:.3g} with rate_tol = {self.rate_tol:g}; r = "
                f"{self.p.r!r}, R = {self.p.R!r}); start from system.initial_state(seed) or move x "
                f"onto the surface with system.project(x)")
        if dF > 1e-14 or rate > 1e-14:
            a = st.project_state(a, self.p.r, self.p.R)
        q, v = st.lift_arrays(a[:3], a[3:], self.p.r, self.p.R)
        return q, v, None

    def _remember(self, q: np.ndarray, v: np.ndarray, w: np.ndarray | None) -> np.ndarray:
        x = st.disk_state(q, v)
        if self.cache_size > 0:
            self._cache[x.tobytes()] = (q, v, w)
            self._cache.move_to_end(x.tobytes())
            while len(self._cache) > self.cache_size:
                self._cache.popitem(last=False)
        self._ledger.add(x[None, :], np.array([st.closure_gap(q, self.p.r, self.p.R)]))
        return x

    # ---------------------------------------------------------------- System interface

    def initial_state(self, seed: int | None = None) -> np.ndarray:
        """A state on the closure surface, deterministic in seed (None means 0).

        Angles: a point of the Schwarz surface projected onto F = 0; velocity: random, tangent,
        |theta_dot| = 0.01 (the paper's "small initial velocity") with a torque law, sqrt(2 W / I)
        with torque ``none``. The speed is ``exact``'s, the point is not: ``exact`` places a uniform
        theta (linkage.geometry.surface_point), so the two start apart at the same seed.
        """
        x = self._disk_initial(seed)
        q, v = st.lift_arrays(x[:3], x[3:], self.p.r, self.p.R)
        return self._remember(q, v, None)

    def advance(self, x, t: float, dt: float, nsteps: int) -> np.ndarray:
        """The disk state after ``nsteps`` steps of ``dt`` (= k engine timesteps) from x at time t."""
        t = checks.step_args(t, dt, nsteps)
        k = self._engine.substeps(float(dt), nsteps)
        q, v, w = self._entry(x)
        q, v, w = self._engine.step(q, v, w, float(t), k * int(nsteps))
        return self._remember(q, v, w)

    def trajectory(self, x, t: float, dt: float, nsamples: int, every: int) -> np.ndarray:
        """(nsamples, 6) disk states after every ``every`` steps of dt (equal to repeated ``advance``)."""
        t = checks.step_args(t, dt, every)
        if not (isinstance(nsamples, (int, np.integer)) and nsamples >= 1):
            raise ValueError(f"nsamples must be a positive integer, got {nsamples!r}")
        k = self._engine.substeps(float(dt), int(every) * int(nsamples))
        q, v, w = self._entry(x)
        per = k * int(every)
        if per <= 64:
            Q, V, w = self._engine.states(q, v, w, float(t), per * int(nsamples), int(nsamples), per)
        else:
            Q = np.empty((nsamples, st.NQ))
            V = np.empty((nsamples, st.NQ))
            tt = float(t)
            for i in range(nsamples):
                q, v, w = self._engine.step(q, v, w, tt, per)
                Q[i], V[i] = q, v
                tt += per * self.timestep
        X = st.disk_state(Q, V)
        self._ledger.add(X, st.closure_gap(Q, self.p.r, self.p.R))
        self._remember(Q[-1].copy(), V[-1].copy(), w)
        return X

    def tangent_basis(self, x) -> np.ndarray:
        """(6, 4) orthonormal basis of the physical tangent space at x: dF = 0 and d(dF/dt) = 0."""
        return self._basis(_float_array(x, (6,), "x")).copy()

    def _basis(self, a: np.ndarray) -> np.ndarray:
        """The physical basis (6, 4) at the disk state a (6,), remembered for the last state.

        The analysis asks for it at the end of an interval and the next advance_tangent at its start.
        """
        key = a.tobytes()
        memo = self._basis_memo
        if memo is not None and memo[0] == key:
            return memo[1]
        B = st.physical_basis(a, self.p.r, self.p.R)
        self._basis_memo = (key, B)
        return B

    def advance_tangent(self, x, t: float, dt: float, nsteps: int, V) -> tuple[np.ndarray, np.ndarray]:
        """State and tangent vectors V (6, k) after ``nsteps`` steps: finite differences of the engine step.

        The columns of V are split into their physical part (in ``tangent_basis``) and the
        constraint-violating rest; each direction is lifted to the full engine state (derivative of
        the consistent lift) and carried by the engine's own step, displaced by fd_eps (``forward``,
        the default: one run per direction; ``central``: +- fd_eps, two), beside the nominal run.
        The physical part costs 4 extra engine steps per step with forward differences, 8 with
        central ones (the 4 basis directions, or 1 / 2 per column for k < 4); the rest, only if
        present, 2 / 4 more. The map is composed from stretches (:func:`segment_lengths`: two for
        a call of 80 engine steps or more, at most FD_SEGMENT each), re-expressed in the physical
        basis at each joint (the small constraint-violating part of the images, the closure's
        compliance, is dropped there as the analysis drops it between calls); their runs share
        the ``threads`` (:meth:`_pipeline`). The state returned is advance's (forward
        differences: to round-off once the angles leave [-pi, pi], see _fd).
        """
        t = checks.step_args(t, dt, nsteps)
        k = self._engine.substeps(float(dt), nsteps)
        Vm = self._check_V(V, 6)
        q, v, w = self._entry(x)
        lengths = segment_lengths(k * int(nsteps))
        x0 = st.disk_state(q, v)
        B = self._basis(x0)
        Ct = B.T @ Vm
        Rn = Vm - B @ Ct
        scale = max(float(np.abs(Vm).max()), 1e-300)
        normal = float(np.abs(Rn).max()) > 1e-10 * scale
        if Vm.shape[1] < 4 and not normal:
            # fewer columns than the basis: each stretch's directions are the images of the last
            tt = float(t)
            for i, n in enumerate(lengths):
                if i:
                    x0 = st.disk_state(q, v)
                    B = self._basis(x0)
                    Ct = B.T @ Vm
                U = B @ Ct
                norms = np.linalg.norm(U, axis=0)
                norms[norms == 0] = 1.0
                dQ, dV = self._lift_derivative(x0, U / norms)
                JQ, JV, (q, v, w) = self._fd(q, v, w, tt, n, dQ, dV)
                Vm = st.disk_state(JQ, JV).T * norms  # (6, k)
                tt += n * self.timestep
            return self._remember(q, v, w), Vm
        U = B
        if normal:
            # the two directions orthogonal to the physical tangent space (first stretch only)
            Nb = np.linalg.qr(B, mode="complete")[0][:, 4:]
            U = np.concatenate([B, Nb], axis=1)
        maps, (q, v, w) = self._pipeline(q, v, w, float(t), lengths, x0, U)
        for U_s, JU in maps:
            Vm = JU @ (U_s.T @ Vm)
        return self._remember(q, v, w), Vm

    def _pipeline(self, q: np.ndarray, v: np.ndarray, w: np.ndarray | None, t: float,
                  lengths: list[int], x0: np.ndarray, U0: np.ndarray):
        """The finite-difference maps of consecutive stretches, run on the pool as their starts are known.

        Stretch s runs its nominal and its perturbed runs from the nominal state at its start (the
        perturbed runs need nothing of the earlier stretches' perturbed ones), along U0 (6, m) for
        the first stretch and the physical basis at its start for the later ones. The nominal runs
        go first and the perturbed ones fill the threads (:func:`schedule`): with 2 threads and 2
        stretches the wall time is 2.5 runs instead of 3 of one batch of 5. Returns the maps
        ``[(U_s (6, m_s), J U_s (6, m_s))]`` and the final nominal (qpos, qvel, warmstart).
        The numbers do not depend on the threads (each run resets its MjData).
        """
        eng = self._engine
        nseg = len(lengths)
        times = [t + self.timestep * float(sum(lengths[:s])) for s in range(nseg)]
        starts: list = [None] * nseg  # (Q, V, shift, U, warm) of each stretch
        ends: list = [None] * nseg
        ready = [threading.Event() for _ in range(nseg)]
        failed = threading.Event()

        def prep(s: int, qs: np.ndarray, vs: np.ndarray, ws: np.ndarray | None, xs: np.ndarray,
                 U: np.ndarray) -> None:
            dQ, dV = self._lift_derivative(xs, U)
            Q, V, shift = self._fd_starts(qs, vs, dQ, dV)
            starts[s] = (Q, V, shift, U, np.zeros(eng.nv) if ws is None else ws,
                         np.empty((Q.shape[0], st.NQ)), np.empty((Q.shape[0], st.NQ)))
            ready[s].set()

        prep(0, q, v, w, x0, U0)
        # runs per stretch: the first along U0 (4 or 6 directions), the later ones along the basis
        runs = [starts[0][0].shape[0]] + [self.fd_runs] * (nseg - 1)
        lists = schedule(lengths, runs, eng.threads)

        def task(i: int, job: tuple[int, int]) -> None:
            try:
                s, j = job
                ready[s].wait()
                if failed.is_set():
                    return
                Q, V, shift, _U, ws, Qo, Vo = starts[s]
                j = Q.shape[0] - 1 if j < 0 else j
                Qo[j], Vo[j], wj = eng.run1(i, Q[j], V[j], ws, times[s], lengths[s])
                if j == Q.shape[0] - 1:  # the nominal: the next stretch can start
                    eng._check_gap(Qo[j], times[s], times[s] + lengths[s] * self.timestep)
                    q1 = Qo[j] + shift if self.fd_scheme == "forward" and shift.any() else Qo[j]
                    ends[s] = (q1, Vo[j].copy(), wj)
                    if s + 1 < nseg:
                        xs = st.disk_state(q1, Vo[j])
                        prep(s + 1, q1, Vo[j].copy(), wj, xs, self._basis(xs))
            except BaseException:
                failed.set()  # wake and stop the other threads (no one waits for a stretch forever)
                for e in ready:
                    e.set()
                raise

        eng.run_lists(lists, task)
        maps = []
        for s in range(nseg):
            Q, _V, shift, U, _ws, Qo, Vo = starts[s]
            JQ, JV, _q1 = self._fd_finish(Qo, Vo, U.shape[1], shift)
            maps.append((U, st.disk_state(JQ, JV).T))
            eng.steps_taken += lengths[s] * Q.shape[0]
        return maps, ends[-1]

    def observe(self, X, t=None) -> dict[str, np.ndarray]:
        """Observables of states X (m, 6) (or (6,)).

        ``W`` disk kinetic energy I sum(theta_dot^2) / 2, ``G`` = sum cos theta, ``cos_theta1``,
        ``theta_dot1``, ``F`` = F(theta; r, R) (exact closure residual of the disk angles, lengths)
        and ``residual``: the mechanism's closure residual max_k |end_k - P0| / R of the engine
        state that produced the row (for rows this system did not produce: of the rods placed at
        the row's angles and aimed at the pins' circumcentre, about sqrt(3) |F| / R).
        """
        Xa = self._observe_rows(X)
        out = self._observe_theta(Xa[:, :3], Xa[:, 3:])
        gap = self._ledger.lookup(Xa)
        miss = np.isnan(gap)
        if miss.any():
            Q, _V = st.lift_arrays(Xa[miss, :3], Xa[miss, 3:], self.p.r, self.p.R)
            gap[miss] = st.closure_gap(Q, self.p.r, self.p.R)
        out["residual"] = gap
        return out
