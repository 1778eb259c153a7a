"""The linkage with massive rods (the twin's exact counterpart) as an analysis.System: state (theta1..3, theta_dot1..3), n = 6, p = 4.

Lengths in units of the disk-centre circle radius, time in the paper's unit, rod mass and
inertias in the units that make the disk inertia ``disk_inertia`` (1: the paper's). The equations
and their derivation are in docs/massive.md; the compiled kernels in
:mod:`linkage.reduced.massive_kernels`. Build with :func:`make_massive`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from linkage import catalog
from linkage.reduced import checks
from linkage.reduced import massive_kernels as MK
from linkage.reduced.base import ReducedSystem, closure_tangent_basis
from linkage.reduced.layout import MODE_PROJECT, MODE_PROJECT_STATE, MODE_RAISE, MODE_TRACK
from linkage.reduced.massive_dynamics import (
    NPAR,
    Q_H,
    Q_INERTIA,
    Q_JROD,
    Q_LAW,
    Q_MASS,
    Q_MU,
    Q_NU,
    Q_R,
    Q_RROD,
)
from linkage.reduced.sysdef import SystemDef, register
from linkage.reduced.systems import DT_CONSERVATIVE, DT_DISSIPATIVE, SMALL_SPEED
from linkage.reduced.torque import CODES, torques

__all__ = ["DEFAULTS", "MASSIVE", "MassiveSystem", "make_massive"]

#: Defaults of the physical parameters besides the law's (the twin's, linkage.catalog).
DEFAULTS: dict[str, float] = {"r": catalog.R_PIN_DEFAULT, "R": catalog.R_ROD_DEFAULT,
                              "rod_mass": catalog.ROD_MASS_DEFAULT, "rod_radius": catalog.ROD_RADIUS_DEFAULT,
                              "disk_inertia": catalog.DISK_INERTIA_DEFAULT}
#: Step of the difference quotient of the acceleration in theta (the Jacobian), radians.
JAC_STEP = 2e-4
#: Physical keywords make_massive takes.
ACCEPTS = ("torque", "mu", "nu", "W", "r", "R", "rod_mass", "rod_radius", "disk_inertia")


class MassiveSystem:
    """The triple linkage with rods of mass m and moment of inertia J about their centres.

    State x = (theta1, theta2, theta3, theta_dot1, theta_dot2, theta_dot3) (rad, rad/time), on the
    closure surface F(theta; r, R) = 0 of ``exact``; n = 6, p = 4. The rods are the twin's: uniform
    cylinders of length R, radius a, mass m, J = m (R^2/12 + a^2/4); disks of inertia I about their
    axles; the torque law acts on the disk axles only. Fixed-step RK4 with the projection of
    ``exact`` after every step; tangent vectors by RK4 on the variational equations.
    Built by :func:`make_massive`; options as the other reduced systems (``project``,
    ``project_tangent``, ``drift_tol``, ``on_drift``, ``input_tol``).
    """

    name = "massive"
    dim = 6
    phys_dim = 4
    autonomous = True
    constrained = True
    state_names = ("theta1", "theta2", "theta3", "theta_dot1", "theta_dot2", "theta_dot3")

    def __init__(self, params: dict[str, Any], *, default_dt: float, project: bool = True,
                 project_tangent: bool = True, drift_tol: float = 1e-10, on_drift: str = "raise",
                 input_tol: float = 1e-6) -> None:
        for nm, v in (("project", project), ("project_tangent", project_tangent)):
            if not isinstance(v, (bool, np.bool_)):
                raise TypeError(f"{nm} must be True or False, got {v!r}")
        if on_drift not in ("raise", "warn"):
            raise ValueError(f"on_drift must be 'raise' or 'warn', got {on_drift!r}")
        self.drift_tol = checks.positive("drift_tol", drift_tol)
        self.input_tol = checks.positive("input_tol", input_tol)
        self.on_drift = on_drift
        self.project_on = bool(project)
        if self.project_on:
            self._mode = MODE_PROJECT if project_tangent else MODE_PROJECT_STATE
        else:
            self._mode = MODE_RAISE if on_drift == "raise" else MODE_TRACK
        self._tracking = not self.project_on
        #: Largest closure residual seen by an unprojected integration (0 while projecting).
        self.max_residual = 0.0
        self.params = dict(params)
        self.default_dt = float(default_dt)
        P = self.params
        p = np.zeros(NPAR)
        p[Q_LAW] = CODES[P["torque"]]
        p[Q_MU] = P.get("mu", 0.0)
        p[Q_NU] = P.get("nu", 0.0)
        p[Q_R] = P["r"]
        p[Q_RROD] = P["R"]
        p[Q_MASS] = P["rod_mass"]
        p[Q_JROD] = self.rod_inertia
        p[Q_INERTIA] = P["disk_inertia"]
        p[Q_H] = JAC_STEP
        self._p = np.ascontiguousarray(p)

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.params.items())
        return f"<MassiveSystem {self.name}({args})>"

    @property
    def rod_inertia(self) -> float:
        """J = m (R^2/12 + a^2/4): each rod's moment of inertia about its centre (z axis), as the twin's."""
        P = self.params
        return P["rod_mass"] * (P["R"] ** 2 / 12.0 + P["rod_radius"] ** 2 / 4.0)

    # ------------------------------------------------------------------ checks
    # The input checks and the kernel-status errors are the shared class's (linkage.reduced.base),
    # so that every reduced system refuses bad input and reports drift with the same words; they
    # read dim, state_names, name, params, _mode, project_on, drift_tol, on_drift, input_tol and
    # max_residual, which this class sets as ReducedSystem does.
    _state = ReducedSystem._state
    _check_status = ReducedSystem._check_status
    _drift = ReducedSystem._drift

    # ------------------------------------------------------------------ System interface

    def initial_state(self, seed: int | None = None) -> np.ndarray:
        """A state on F = 0, deterministic in seed (None means 0).

        The same angles and velocity direction as ``exact``'s ``initial_state(seed)`` (linkage.geometry.surface_point, a random
        tangent velocity); |theta_dot| = 0.01 with a torque law, and with torque ``none`` scaled so
        that the total kinetic energy (rods included) is ``W``.
        """
        from linkage.geometry import surface_point

        rng = checks.rng(seed)
        th = surface_point(rng, self.params["r"], self.params["R"])
        x = self.project(np.concatenate([th, np.zeros(3)]))
        g = MK.massive_constraint_values(x[None, :], self._p)[2][0]
        v = rng.normal(size=3)
        v -= (v @ g) / (g @ g) * g
        x[3:6] = v * (SMALL_SPEED / np.linalg.norm(v))
        x = self.project(x)
        if self.params["torque"] == "none":
            E = float(self.energy(x))
            x[3:6] *= math.sqrt(self.params["W"] / E)
            x = self.project(x)
        return x

    def advance(self, x, t: float, dt: float, nsteps: int) -> np.ndarray:
        """State (6,) after ``nsteps`` RK4 steps of ``dt`` from x at time t (x is not modified).

        x may be off the closure by at most ``input_tol`` (it is projected first).
        """
        return self.trajectory(x, t, dt, 1, nsteps)[0]

    def trajectory(self, x, t: float, dt: float, nsamples: int, every: int) -> np.ndarray:
        """(nsamples, 6) states after every ``every`` RK4 steps, in one compiled call (equals repeated advance)."""
        t = checks.step_args(t, dt, every)
        if not (isinstance(nsamples, (int, np.integer)) and nsamples >= 1):
            raise ValueError(f"nsamples must be a positive integer, got {nsamples!r}")
        checks.step_total(nsamples, every)
        a = self._state(x)
        X, st, maxres, rows = MK.massive_trajectory(a, t, float(dt), int(nsamples), int(every), self._p,
                                                    self._mode, self.drift_tol, self.input_tol)
        if st or self._tracking:
            self._check_status(st, maxres, rows * int(every), t, float(dt), a)
        return X

    def advance_tangent(self, x, t: float, dt: float, nsteps: int, V) -> tuple[np.ndarray, np.ndarray]:
        """State (6,) and tangent vectors V (6, k) after ``nsteps`` steps.

        The RK4 step's Jacobian, then the linearised projection unless ``project_tangent=False``.
        """
        t = checks.step_args(t, dt, nsteps)
        a = self._state(x)
        try:
            Vm = np.ascontiguousarray(V, dtype=np.float64)
        except (TypeError, ValueError):
            raise TypeError(f"V must be a real array of shape (6, k), got {V!r}") from None
        if Vm.ndim != 2 or Vm.shape[0] != 6 or Vm.shape[1] < 1:
            raise ValueError(f"V must have shape (6, k) with k >= 1, got shape {Vm.shape}")
        out, Vo, st, maxres, done = MK.massive_tangent(a, t, float(dt), int(nsteps), Vm, self._p, self._mode,
                                                       self.drift_tol, self.input_tol)
        if st or self._tracking:
            self._check_status(st, maxres, done, t, float(dt), a)
        return out, Vo

    def tangent_basis(self, x) -> np.ndarray:
        """(6, 4) orthonormal basis of the perturbations keeping F = 0 and F_dot = 0 (as ``exact``)."""
        a = self._state(x)
        _C, _Cd, g, H, _lam, _E = MK.massive_constraint_values(a[None, :], self._p)
        return closure_tangent_basis(g[0], H[0], a[3:6])

    def observe(self, X, t=None) -> dict[str, np.ndarray]:
        """Observables (m,) of states X (m, 6) (or (6,)).

        ``W`` total kinetic energy w^T M(theta) w / 2 (disks and rods), ``W_disks`` = I sum w^2 / 2,
        ``W_rods`` = W - W_disks, ``G`` = sum cos theta, ``F`` = F(theta; r, R), ``residual`` =
        max(|F|, |F_dot|) (lengths, lengths/time), ``Lambda`` the multiplier, ``power`` = sum_k M_k w_k
        (the torque law's power), ``cos_theta1``, ``theta_dot1``.
        """
        Xa = checks.state_rows(X, 6)
        C, Cd, _g, _H, lam, E = MK.massive_constraint_values(np.ascontiguousarray(Xa), self._p)
        v = Xa[:, 3:6]
        Wd = 0.5 * self.params["disk_inertia"] * np.einsum("ij,ij->i", v, v)
        return {
            "W": E,
            "W_disks": Wd,
            "W_rods": E - Wd,
            "G": np.cos(Xa[:, :3]).sum(axis=1),
            "F": C,
            "residual": np.maximum(np.abs(C), np.abs(Cd)),
            "Lambda": lam,
            "power": np.einsum("ij,ij->i", self._torques(v), v),
            "cos_theta1": np.cos(Xa[:, 0]),
            "theta_dot1": Xa[:, 3].copy(),
        }

    # ------------------------------------------------------------------ extras

    def _torques(self, v: np.ndarray) -> np.ndarray:
        return torques(self.params["torque"], self.params.get("mu", 0.0), self.params.get("nu", 0.0), v)

    def energy(self, x) -> float:
        """Total kinetic energy w^T M(theta) w / 2 of state x (6,) (disks and rods)."""
        a = self._state(x)
        return float(MK.massive_constraint_values(a[None, :], self._p)[5][0])

    def residual(self, x) -> float:
        """max(|F|, |F_dot|) at state x (lengths; lengths per time)."""
        a = self._state(x)
        C, Cd, _g, _H, _lam, _E = MK.massive_constraint_values(a[None, :], self._p)
        return float(max(abs(C[0]), abs(Cd[0])))

    def project(self, x) -> np.ndarray:
        """X projected onto the closure (angles by Newton along grad F, then the velocity), as ``exact``."""
        a = self._state(x)
        out, it = MK.massive_project(a, self._p)
        if it > MK.MAXIT or not np.all(np.isfinite(out)):
            raise ValueError(f"{self.name}: cannot project x = {a} onto the constraint (Newton did not "
                             f"converge); start closer to the surface, e.g. from initial_state(seed)")
        return out

    def multiplier(self, x) -> float:
        """The multiplier Lambda at x: M theta_ddot + c = Q - Lambda grad F."""
        a = self._state(x)
        return float(MK.massive_constraint_values(a[None, :], self._p)[4][0])

    def dynamics(self, x) -> dict[str, Any]:
        """The terms of the equations at x (6,).

        ``M`` (3, 3) mass matrix, ``c`` (3,) velocity terms,
        ``Q`` (3,) torques on the disks, ``grad_F`` (3,), ``hess_F`` (3, 3), ``Lambda``,
        ``theta_ddot`` (3,) with M theta_ddot + c = Q - Lambda grad_F, ``E`` total kinetic energy.
        """
        a = self._state(x)
        M, c, Q, g, H, lam, acc, _h2, _K = MK.massive_dynamics(a, self._p)
        return {"M": M, "c": c, "Q": Q, "grad_F": g.copy(), "hess_F": H.copy(), "Lambda": float(lam),
                "theta_ddot": acc, "E": float(0.5 * a[3:6] @ M @ a[3:6])}

    def vector_field(self, x, t: float = 0.0) -> np.ndarray:
        """dx/dt (6,) at x."""
        return MK.massive_field_jacobian(self._state(x), self._p)[0]

    def jacobian(self, x, t: float = 0.0) -> np.ndarray:
        """The Jacobian (6, 6) of the vector field at x (d/dw analytic, d/dtheta a 4-point difference)."""
        return MK.massive_field_jacobian(self._state(x), self._p)[1]

    def divergence(self, x, t: float = 0.0) -> float:
        """Trace of the field's Jacobian at x (1/time): the analytic d theta_ddot / d w block only."""
        return float(np.trace(self.jacobian(x, t)))


def _default_dt(params: dict[str, Any]) -> float:
    """0.02 min(1, I) with a law, 0.01 sqrt(0.3 I / W) without (exact's when I = 1)."""
    inertia = params["disk_inertia"]
    if params["torque"] == "none":
        return DT_CONSERVATIVE * math.sqrt(catalog.W_DEFAULT * inertia / params["W"])
    return DT_DISSIPATIVE * min(1.0, inertia)


def _make(definition: SystemDef, params: dict[str, Any], opts: dict[str, Any]) -> MassiveSystem:
    return MassiveSystem(params, default_dt=_default_dt(params), **opts)


#: The registered system ``massive`` (its own class and kernels; the parameters as every system's).
MASSIVE = register(SystemDef(
    "massive", catalog.SYSTEM_INFO["massive"].state, params=ACCEPTS[1:], laws=catalog.TORQUES, torque="self",
    defaults=DEFAULTS, make=_make))


def make_massive(**params: Any) -> MassiveSystem:
    """Build the massive-rod linkage (registry name ``"massive"``; the same as ``make_reduced("massive", ...)``).

    Keywords: ``torque`` (``"none"``, ``"energy"`` = law (15), ``"self"`` = law (18); default
    ``"self"``), ``mu``, ``nu`` (defaults the paper's: 0.12 / 0.06 and 1.5; not with torque
    ``"none"``), ``W`` (torque ``"none"`` only: total kinetic energy of the initial state, default
    0.3), ``r`` (0.1), ``R`` (1.0), ``rod_mass`` (0.01, >= 0; 0 is the ``exact`` model with disk
    inertia I), ``rod_radius`` (0.01, >= 0), ``disk_inertia`` (1.0, > 0); options ``project``,
    ``project_tangent``, ``drift_tol``, ``on_drift``, ``input_tol`` as the other reduced systems.
    Keywords given as ``None`` are ignored; unknown ones raise ``TypeError`` naming them, bad values
    ``ValueError`` naming the parameter (linkage.catalog's ranges; r and R by check_assembly).
    """
    return MASSIVE.build(**params)
