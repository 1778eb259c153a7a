"""The twin in its 12-D engine state z = (theta1..3, psi1..3, theta_dot1..3, psi_dot1..3) (radians, rad/time), p = 4."""

from __future__ import annotations

import numpy as np

from linkage.reduced import checks
from linkage.twin import state as st
from linkage.twin.base import FD_SEGMENT, _float_array, _TwinBase

#: Order of the 12-D full state: (theta1..3, psi1..3, theta_dot1..3, psi_dot1..3).
FULL_ORDER = np.array([0, 2, 4, 1, 3, 5])


class TwinFullSystem(_TwinBase):
    """The twin in its full engine state z = (theta1..3, psi1..3, theta_dot1..3, psi_dot1..3) (n = 12).

    For the unrestricted spectrum: 4 physical exponents and 8 constraint-violating ones (the soft
    loop closure's decay, strongly negative). ``tangent_basis`` spans the lifted physical
    directions (p = 4), so the physical spectrum is the same as :class:`TwinSystem`'s.
    """

    dim = 12
    #: Central differences by default: along the constraint-violating directions (stiff, strongly
    #: curved) forward differences err ~5e-5 of |J| over 0.2 time units against central's 3e-7, and
    #: the 8 strongly negative exponents of the unrestricted spectrum need the accuracy.
    fd_default = "central"

    def to_engine(self, z) -> tuple[np.ndarray, np.ndarray]:
        """(qpos (6,), qvel (6,)) of the full state z (12,)."""
        a = np.asarray(z, dtype=float)
        q = np.empty(st.NQ)
        v = np.empty(st.NQ)
        q[FULL_ORDER] = a[:6]
        v[FULL_ORDER] = a[6:]
        return q, v

    @staticmethod
    def from_engine(q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """The full state (..., 12) of qpos, qvel (..., 6)."""
        return np.concatenate([np.asarray(q)[..., FULL_ORDER], np.asarray(v)[..., FULL_ORDER]], axis=-1)

    def lift(self, x) -> np.ndarray:
        """The consistent full state (12,) of a disk state x (6,) on the closure surface."""
        a = _float_array(x, (6,), "x")
        q, v = st.lift_arrays(a[:3], a[3:], self.p.r, self.p.R)
        return self.from_engine(q, v)

    def initial_state(self, seed: int | None = None) -> np.ndarray:
        """The lift of the disk initial state (the same as :class:`TwinSystem` draws)."""
        return self.lift(self._disk_initial(seed))

    def advance(self, x, t: float, dt: float, nsteps: int) -> np.ndarray:
        """The full state after ``nsteps`` steps of ``dt`` (= k engine timesteps)."""
        t = checks.step_args(t, dt, nsteps)
        k = self._engine.substeps(float(dt), nsteps)
        q, v = self.to_engine(_float_array(x, (12,), "x"))
        q, v, _w = self._engine.step(q, v, None, float(t), k * int(nsteps))
        return self.from_engine(q, v)

    def trajectory(self, x, t: float, dt: float, nsamples: int, every: int) -> np.ndarray:
        """(nsamples, 12) full states after every ``every`` steps of dt."""
        t = checks.step_args(t, dt, every)
        if not (isinstance(nsamples, (int, np.integer)) and nsamples >= 1):
            raise ValueError(f"nsamples must be a positive integer, got {nsamples!r}")
        k = self._engine.substeps(float(dt), int(every) * int(nsamples))
        q, v = self.to_engine(_float_array(x, (12,), "x"))
        per = k * int(every)
        Q, V, _w = self._engine.states(q, v, None, float(t), per * int(nsamples), int(nsamples), per)
        return self.from_engine(Q, V)

    def tangent_basis(self, x) -> np.ndarray:
        """(12, 4) orthonormal basis of the lifted physical tangent space at the full state x."""
        a = _float_array(x, (12,), "x")
        q, v = self.to_engine(a)
        xd = st.disk_state(q, v)
        B = st.physical_basis(xd, self.p.r, self.p.R)
        dQ, dV = self._lift_derivative(xd, B)
        L = self.from_engine(dQ, dV).T  # (12, 4)
        Qm, _ = np.linalg.qr(L)
        return np.ascontiguousarray(Qm)

    def advance_tangent(self, x, t: float, dt: float, nsteps: int, V) -> tuple[np.ndarray, np.ndarray]:
        """State and tangent vectors V (12, k) after ``nsteps`` steps.

        Finite differences along each column (``fd_scheme``: forward, one engine run per
        column, or central, two; plus the nominal run).
        """
        t = checks.step_args(t, dt, nsteps)
        k = self._engine.substeps(float(dt), nsteps)
        Vm = self._check_V(V, 12)
        q, v = self.to_engine(_float_array(x, (12,), "x"))
        total = k * int(nsteps)
        tt = float(t)
        done = 0
        w = None
        while done < total:
            n = min(FD_SEGMENT, total - done)
            norms = np.linalg.norm(Vm, axis=0)
            norms[norms == 0] = 1.0
            U = Vm / norms
            dQ, dV = self.to_engine_batch(U.T)
            JQ, JV, (q, v, w) = self._fd(q, v, w, tt, n, dQ, dV)
            Vm = self.from_engine(JQ, JV).T * norms
            tt += n * self.timestep
            done += n
        return self.from_engine(q, v), Vm

    @staticmethod
    def to_engine_batch(Z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(qpos (k, 6), qvel (k, 6)) of full states or directions Z (k, 12)."""
        Q = np.empty((Z.shape[0], st.NQ))
        V = np.empty((Z.shape[0], st.NQ))
        Q[:, FULL_ORDER] = Z[:, :6]
        V[:, FULL_ORDER] = Z[:, 6:]
        return Q, V

    def observe(self, X, t=None) -> dict[str, np.ndarray]:
        """As :meth:`TwinSystem.observe`, from full states X (m, 12); ``residual`` exact from the rod joints."""
        Xa = self._observe_rows(X)
        Q, V = self.to_engine_batch(Xa)
        out = self._observe_theta(Q[:, st.THETA_IDX], V[:, st.THETA_IDX])
        out["residual"] = st.closure_gap(Q, self.p.r, self.p.R)
        return out
