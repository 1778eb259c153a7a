"""Shared parts of the 6-D and 12-D twins: parameters, initial state, the finite-difference engine step along lifted directions (k, 6), observables."""

from __future__ import annotations

import math
from typing import Any

import mujoco
import numpy as np

from linkage import geometry
from linkage.reduced import checks
from linkage.twin import state as st
from linkage.twin.builder import TwinParams
from linkage.twin.engine import _Engine

TWO_PI = 2.0 * math.pi

#: Longest stretch (engine steps) over which a finite-difference tangent map is taken in one go.
FD_SEGMENT = 1000
#: Finite-difference schemes of the tangent map and their default increments (docs/twin.md, Tangent
#: map: the error balance a h + b / h of the forward scheme, a h^2 + b / h of the central one).
FD_SCHEMES = {"forward": 1e-6, "central": 1e-5}
#: The 6-D twin's default scheme: forward (4 + 1 engine runs per step instead of 8 + 1; error ~1e-6
#: of |J|). The 12-D twin keeps central differences (TwinFullSystem.fd_default).
FD_DEFAULT = "forward"
#: Step of the central differences of the consistent lift (disk state -> qpos, qvel) along a direction.
LIFT_H = 1e-5


def _float_array(x, shape: tuple[int, ...], name: str) -> np.ndarray:
    """A finite float64 copy of ``x`` of shape ``shape`` (:func:`linkage.reduced.checks.state_array`)."""
    return checks.state_array(x, (shape,), name)


class _TwinBase:
    """Shared parts of the 6-D and 12-D twins."""

    name = "twin"
    autonomous = True
    phys_dim = 4
    #: The finite-difference scheme when ``fd_scheme`` is not given.
    fd_default = FD_DEFAULT
    #: The shortest QR interval (time units) the tangent map is meant for: every advance_tangent
    #: call has a fixed cost (the basis, the lift's derivative, the batch; with the analysis' QR
    #: ~0.3-1 ms, 10-40 engine steps) that 100 engine steps amortise (docs/twin.md, Speed).
    ortho_time = 0.1

    def __init__(self, p: TwinParams, *, W: float | None = None, input_tol: float = 1e-6,
                 rate_tol: float = 1e-5, fd_scheme: str | None = None, fd_eps: float | None = None,
                 gap_tol: float = 1e-4, threads: int | None = None):
        self.p = p
        self.rate_tol = checks.tolerance("rate_tol", rate_tol)
        gap_tol = checks.tolerance("gap_tol", gap_tol, what="largest closure residual / R accepted")
        input_tol = checks.tolerance("input_tol", input_tol)
        if fd_scheme is None:
            fd_scheme = self.fd_default
        if not isinstance(fd_scheme, str) or fd_scheme not in FD_SCHEMES:
            raise ValueError(f"fd_scheme must be one of {', '.join(FD_SCHEMES)} (finite differences of "
                             f"the tangent map), got {fd_scheme!r}")
        if fd_eps is None:
            fd_eps = FD_SCHEMES[fd_scheme]
        fd_eps = checks.tolerance("fd_eps", fd_eps, hi=1e-2,
                                  what="finite-difference step of the tangent map")
        self._engine = _Engine(p, gap_tol=gap_tol, threads=threads)
        self.input_tol = float(input_tol)
        self.fd_scheme = fd_scheme
        self.fd_eps = float(fd_eps)
        self.default_dt = self._engine.timestep
        params: dict[str, Any] = {"torque": p.torque}
        if p.torque != "none":
            params.update(mu=p.mu, nu=p.nu)
        params.update(r=p.r, R=p.R, rod_mass=p.rod_mass, dt=p.timestep, integrator=p.integrator,
                      disk_inertia=p.disk_inertia, solref=list(p.solref), solimp=list(p.solimp),
                      regularizer=p.regularizer)
        if p.imperfections is not None:  # manufacturing imperfections (linkage.twin.imperfections)
            params["imperfections"] = p.imperfections.nonzero()
        self.W0 = None
        if p.torque == "none":
            self.W0 = 0.3 if W is None else checks.kinetic_energy(W)
            params["W"] = self.W0
        self.params = params

    # ---------------------------------------------------------------- properties

    @property
    def model(self) -> mujoco.MjModel:
        """The compiled model (the twin's own; treat as read-only)."""
        return self._engine.model

    @property
    def timestep(self) -> float:
        """The engine timestep (time units); ``advance`` takes dt = k * timestep."""
        return self._engine.timestep

    @property
    def threads(self) -> int:
        """Threads of the tangent map's engine runs (``make_twin(threads=...)``).

        Default: ``$LINKAGE_TWIN_THREADS``, else 1 inside a Dask worker, else min(2, cores).
        """
        return self._engine.threads

    @property
    def fd_runs(self) -> int:
        """Engine runs per step of the physical tangent map along the p = 4 basis (nominal included)."""
        return (2 if self.fd_scheme == "central" else 1) * self.phys_dim + 1

    @property
    def engine_steps(self) -> int:
        """Engine steps taken so far by this system (nominal and finite-difference ones)."""
        return self._engine.steps_taken

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.params.items())
        return f"<{type(self).__name__} {self.name}({args})>"

    # ---------------------------------------------------------------- helpers

    def _disk_initial(self, seed: int | None) -> np.ndarray:
        """The disk state (6,) of initial_state: a Schwarz-surface point moved onto F = 0, a tangent velocity.

        From one rng: :func:`linkage.geometry.schwarz_point` (sum cos theta = 0) placed on F = 0 by
        Newton along grad F, then :func:`linkage.geometry.tangent_velocity` of norm 0.01 (torque
        ``none``: sqrt(2 W / I)), projected. Not the reduced ``exact`` model's draw (a uniform theta
        placed on F = 0, :func:`linkage.geometry.surface_point`): the two start from different states
        at the same seed (the numbers of docs/twin.md at ``initial_state(0)`` are of this draw).
        """
        from linkage.reduced.systems import SMALL_SPEED

        rng = checks.rng(seed)
        th = st.project_theta(geometry.schwarz_point(rng), self.p.r, self.p.R)
        g = geometry.closure_grad(th, self.p.r, self.p.R)
        speed = math.sqrt(2.0 * self.W0 / self.p.disk_inertia) if self.W0 is not None else SMALL_SPEED
        w = geometry.tangent_velocity(rng, g, speed)
        return np.concatenate([th, st.project_omega(th, w, self.p.r, self.p.R)])

    def _lift_derivative(self, x: np.ndarray, U: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Directional derivatives (dqpos (k, 6), dqvel (k, 6)) of the lift at disk state x along U (6, k)."""
        return st.lift_derivative_nb(np.ascontiguousarray(x, dtype=np.float64),
                                     np.ascontiguousarray(U, dtype=np.float64), float(self.p.r), LIFT_H)

    def _fd(self, q0: np.ndarray, v0: np.ndarray, warm, t: float, n: int, dQ: np.ndarray,
            dV: np.ndarray) -> tuple[np.ndarray, np.ndarray, tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """Differences (k, 6), (k, 6) of the n-step map's (qpos, qvel) along (dQ, dV) (k, 6).

        One batch runs the perturbed states and, last, the nominal one: ``forward``, k + 1 states,
        (x(s + h d) - x(s)) / h; ``central``, 2k + 1, (x(s + h d) - x(s - h d)) / (2 h). The map
        is 2 pi-periodic in the angles: the perturbed runs start from the angles reduced to
        [-pi, pi] (their digits carry h d). Returns also the nominal (qpos, qvel, warmstart) after
        the n steps: central, the run from the given angles (``advance``'s numbers bit for bit);
        forward, the run from the reduced angles (the difference's base), shifted back by the same
        multiples of 2 pi (equal to advance's bit for bit if the angles are within [-pi, pi], else
        to round-off).
        """
        Q, V, shift = self._fd_starts(q0, v0, dQ, dV)
        w0 = np.zeros(self._engine.nv) if warm is None else warm
        Qo, Vo, w1 = self._engine.final_states(Q, V, w0, t, n)
        self._engine._check_gap(Qo[-1], t, t + n * self.timestep)
        JQ, JV, q1 = self._fd_finish(Qo, Vo, dQ.shape[0], shift)
        return JQ, JV, (q1, Vo[-1], w1)

    def _fd_starts(self, q0: np.ndarray, v0: np.ndarray, dQ: np.ndarray,
                   dV: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The runs' initial (qpos (m, 6), qvel (m, 6)) of :meth:`_fd` (the nominal last) and the angles' 2 pi shift (6,)."""
        eps = self.fd_eps
        shift = TWO_PI * np.round(q0 / TWO_PI)
        qw = q0 - shift
        if self.fd_scheme == "forward":
            Q = np.concatenate([qw + eps * dQ, qw[None, :]])
            V = np.concatenate([v0 + eps * dV, v0[None, :]])
        else:
            Q = np.concatenate([qw + eps * dQ, qw - eps * dQ, q0[None, :]])
            V = np.concatenate([v0 + eps * dV, v0 - eps * dV, v0[None, :]])
        return Q, V, shift

    def _fd_finish(self, Qo: np.ndarray, Vo: np.ndarray, k: int,
                   shift: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Differences (k, 6), (k, 6) of :meth:`_fd` from the runs' final states (m, 6), and the nominal qpos (6,)."""
        eps = self.fd_eps
        q1 = Qo[-1]
        if self.fd_scheme == "forward":
            JQ, JV = (Qo[:k] - q1) / eps, (Vo[:k] - Vo[-1]) / eps
            if shift.any():
                q1 = q1 + shift
        else:
            JQ, JV = (Qo[:k] - Qo[k : 2 * k]) / (2 * eps), (Vo[:k] - Vo[k : 2 * k]) / (2 * eps)
        return JQ, JV, q1

    @staticmethod
    def _check_V(V, dim: int) -> np.ndarray:
        try:
            Vm = np.array(V, dtype=np.float64)
        except (TypeError, ValueError):
            raise TypeError(f"V must be a real array of shape ({dim}, k), got {V!r}") from None
        if Vm.ndim != 2 or Vm.shape[0] != dim or Vm.shape[1] < 1:
            raise ValueError(f"V must have shape ({dim}, k) with k >= 1, got shape {Vm.shape}")
        if not np.all(np.isfinite(Vm)):
            raise ValueError("V must be finite")
        return Vm

    def _observe_theta(self, Th: np.ndarray, Om: np.ndarray) -> dict[str, np.ndarray]:
        F = geometry.closure(Th, self.p.r, self.p.R)
        return {
            "W": 0.5 * self.p.disk_inertia * np.einsum("ij,ij->i", Om, Om),
            "G": np.cos(Th).sum(axis=1),
            "cos_theta1": np.cos(Th[:, 0]),
            "theta_dot1": Om[:, 0].copy(),
            "F": np.atleast_1d(F).astype(float),
        }

    def _observe_rows(self, X) -> np.ndarray:
        Xa = checks.state_rows(X, self.dim)
        return Xa
