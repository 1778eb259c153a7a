"""The shared class of the reduced systems: analysis.System on top of the compiled kernels."""

from __future__ import annotations

import math
import warnings
from typing import Any

import numpy as np

from linkage import catalog
from linkage.reduced import checks
from linkage.reduced.dop853 import TABLES
from linkage.reduced.layout import (
    BADINPUT,
    DRIFT,
    MAXSTEPS,
    MODE_FREE,
    MODE_PROJECT,
    MODE_PROJECT_STATE,
    MODE_RAISE,
    MODE_TRACK,
    NONFINITE,
    OFFSURFACE,
    pack,
)
from linkage.reduced.projection import MAXIT, TOL_POS


class ConstraintDriftError(ValueError):
    """The constraint residual exceeded ``drift_tol`` while integrating with the projection off."""


class ConstraintDriftWarning(RuntimeWarning):
    """The constraint residual exceeded ``drift_tol`` (``on_drift="warn"``, projection off)."""


def closure_tangent_basis(g: np.ndarray, H: np.ndarray, v: np.ndarray) -> np.ndarray:
    """(6, 4) orthonormal basis of the perturbations keeping a closure F = 0 and F_dot = 0.

    ``g`` (3,) is grad F, ``H`` (3, 3) its Hessian, ``v`` (3,) the velocities: the normals of the
    two constraints are (g, 0) and (H v, g); the basis spans their orthogonal complement.
    """
    A = np.zeros((6, 2))
    A[:3, 0] = g
    A[:3, 1] = H @ v
    A[3:, 1] = g
    Q, _ = np.linalg.qr(A, mode="complete")
    return np.ascontiguousarray(Q[:, 2:])


class ReducedSystem:
    """A reduced model of the paper as an :class:`analysis.System`.

    Parameters
    ----------
    definition : its :class:`linkage.reduced.sysdef.SystemDef` (name, state, kernels, rules).
    params : the checked physical parameters (``params``; the kernels' vector is packed from them).
    project : constrained systems only: project onto the constraint after each step (default True).
        With ``project=False`` the residual max(|C|, |C_dot|) is checked after every step against
        ``drift_tol`` and ``on_drift`` says what happens when it is exceeded: ``"raise"``
        (:class:`ConstraintDriftError`) or ``"warn"`` (:class:`ConstraintDriftWarning`, and the
        largest residual seen is kept in ``max_residual``). Never silently accepted.
    project_tangent : with ``project``, also map the tangent vectors by the linearised projection
        (default True: they stay in the physical tangent space and the normal directions are
        annihilated). False: the tangent vectors follow the unprojected RK4 step along the projected
        orbit, so the full 6-D spectrum shows the paper's two neutral non-physical exponents.
    input_tol : constrained, projected systems: states handed to ``advance`` may be off the
        constraint by at most this residual (they are projected first); farther ones are refused.

    ``default_dt`` (the step the command line uses when ``--dt`` is not given) comes from the
    definition's rule. State: ``definition.state``, e.g. ``(theta1, theta2, theta3, theta_dot1,
    theta_dot2, theta_dot3)`` (radians, radians per time unit) or, for the circuits,
    ``(theta1..3, u1..3, w)`` with dimensionless time tau.
    """

    def __init__(self, definition, params: dict[str, Any], *, project: bool = True,
                 project_tangent: bool = True, drift_tol: float = 1e-10, on_drift: str = "raise",
                 input_tol: float = 1e-6) -> None:
        kern = definition.kernels
        self.definition = definition
        self.name = name = definition.name
        self.state_names = tuple(definition.state)
        self.dim = len(self.state_names)
        if kern.dim != self.dim:
            raise ValueError(f"{name}: the kernels were built for dim={kern.dim} but the state has "
                             f"{self.dim} components; pass dim={self.dim} to kernels.build")
        self.constrained = bool(kern.constrained)
        self.phys_dim = 4 if self.constrained else self.dim
        self.autonomous = bool(kern.autonomous)
        self.params = dict(params)
        self.default_dt = float(definition.default_dt(self.params))
        law = definition.law(self.params)
        self._p = pack(self.params, None if law is None else catalog.LAWS[law].code)
        for nm, v in (("project", project), ("project_tangent", project_tangent)):
            if not isinstance(v, (bool, np.bool_)):
                raise TypeError(f"{nm} must be True or False, got {v!r}")
        drift_tol = checks.positive("drift_tol", drift_tol)
        if on_drift not in ("raise", "warn"):
            raise ValueError(f"on_drift must be 'raise' or 'warn', got {on_drift!r}")
        input_tol = checks.positive("input_tol", input_tol)
        self.project_on = bool(project) if self.constrained else False
        if not self.constrained and not (project and project_tangent):
            raise TypeError(f"project=False and project_tangent=False apply only to the constrained "
                            f"systems ({', '.join(catalog.CONSTRAINED_SYSTEMS)}), not to {name!r}")
        self.drift_tol = float(drift_tol)
        self.on_drift = on_drift
        self.input_tol = float(input_tol)
        if not self.constrained:
            self._mode = MODE_FREE
        elif self.project_on:
            self._mode = MODE_PROJECT if project_tangent else MODE_PROJECT_STATE
        else:
            self._mode = MODE_RAISE if on_drift == "raise" else MODE_TRACK
        #: Largest constraint residual seen by an unprojected integration (0 while projecting).
        self.max_residual = 0.0
        self._tracking = self._mode in (MODE_RAISE, MODE_TRACK)
        self._k_traj, self._k_tan, self._k_fj, self._k_dop = kern.trajectory, kern.tangent, \
            kern.field_jacobian, kern.dop853
        self._k_cv, self._k_proj = kern.constraint_values, kern.project
        self._k_tan8 = kern.tangent8

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.params.items())
        return f"<{type(self).__name__} {self.name}({args})>"

    # ------------------------------------------------------------------ input checks

    def _state(self, x, name: str = "x") -> np.ndarray:
        return checks.state_array(x, ((self.dim,),), name, ", ".join(self.state_names))

    def _entry_state(self, x) -> np.ndarray:
        """Checked copy of x; projected (if within input_tol) for the projected constrained systems."""
        a = self._state(x)
        if not self.constrained:
            return a
        res = self.residual(a)
        if self.project_on:
            if res > self.input_tol:
                raise ValueError(
                    f"x is off the constraint of {self.name!r} by residual {res:.3g} > input_tol="
                    f"{self.input_tol:g}; start from system.initial_state(seed) or system.project(x)")
            if res > TOL_POS:
                a = self.project(a)
        elif res > self.drift_tol:
            self._drift(res, 0, 0.0, 0.0)
        return a

    def _drift(self, res: float, steps: int, t: float, dt: float) -> None:
        self.max_residual = max(self.max_residual, res)
        msg = (f"{self.name}: constraint residual max(|C|, |C_dot|) = {res:.3g} exceeded drift_tol="
               f"{self.drift_tol:g} after {steps} steps (t = {t + steps * dt:.6g}) with the projection "
               f"off; use project=True (default) or a smaller dt")
        if self.on_drift == "raise":
            raise ConstraintDriftError(msg)
        warnings.warn(msg, ConstraintDriftWarning, stacklevel=3)

    def _fast_state(self, x, name: str = "x") -> np.ndarray:
        """The state as a C-contiguous float64 array.

        X as a C-contiguous float64 (n,) array without a copy where possible (the kernels copy;
        they check finiteness and the constraint themselves).
        """
        try:
            a = np.ascontiguousarray(x, dtype=np.float64)
        except (TypeError, ValueError):
            raise TypeError(f"{name} must be a real array of shape ({self.dim},), got {x!r}") from None
        if a.shape != (self.dim,):
            raise ValueError(f"{name} must have shape ({self.dim},) ({', '.join(self.state_names)}), "
                             f"got shape {a.shape}")
        return a

    def _check_status(self, status: int, maxres: float, done: int, t: float, dt: float, x) -> None:
        """Turn a kernel status into the documented error (or drift warning)."""
        if status == BADINPUT:
            raise ValueError(f"{self.name}: x (and V) must be finite, got x = {x!r}")
        if status == OFFSURFACE:
            raise ValueError(
                f"x is off the constraint of {self.name!r} by residual {maxres:.3g} > input_tol="
                f"{self.input_tol:g}; start from system.initial_state(seed) or system.project(x)")
        if status == NONFINITE:
            raise ValueError(f"{self.name}: the state became non-finite within {done} steps from "
                             f"t = {t:.6g} (dt = {dt:g}); reduce dt or check the parameters {self.params}")
        if status == DRIFT and self.project_on:
            raise ValueError(f"{self.name}: projection onto the constraint failed to converge after "
                             f"{done} steps (t = {t + done * dt:.6g}); reduce dt")
        if self._mode in (MODE_RAISE, MODE_TRACK):
            self.max_residual = max(self.max_residual, maxres)
            if status == DRIFT or maxres > self.drift_tol:
                self._drift(maxres, done, t, dt)

    # ------------------------------------------------------------------ System interface

    def initial_state(self, seed: int | None = None) -> np.ndarray:
        """A valid initial state, deterministic in seed.

        A state on the constraint (if any), deterministic in seed (None means 0): the
        definition's rule (linkage.reduced.systems), e.g. a point of the surface and a random
        tangent velocity, |theta_dot| = sqrt(2 W) without torque and 0.01 with a law.
        """
        return self.definition.initial_state(self, checks.rng(seed))

    def advance(self, x, t: float, dt: float, nsteps: int) -> np.ndarray:
        """State after ``nsteps`` RK4 steps of ``dt`` from ``x`` at time ``t`` (x is not modified).

        Constrained, projected systems: x may be off the constraint by at most ``input_tol`` (it is
        projected first); the state is projected after every step.
        """
        t = checks.step_args(t, dt, nsteps)
        a = self._fast_state(x)
        X, st, maxres, _rows = self._k_traj(a, t, float(dt), 1, int(nsteps), self._p,
                                            self._mode, self.drift_tol, self.input_tol)
        if st or self._tracking:
            self._check_status(st, maxres, int(nsteps), float(t), float(dt), a)
        return X[0]

    def trajectory(self, x, t: float, dt: float, nsamples: int, every: int) -> np.ndarray:
        """States sampled every ``every`` RK4 steps.

        (nsamples, n) states after every ``every`` RK4 steps, in one compiled call; equals
        repeated :meth:`advance` (to round-off in the time of the circuit's carrier).
        """
        t = checks.step_args(t, dt, every)
        if not (isinstance(nsamples, (int, np.integer)) and nsamples >= 1):
            raise ValueError(f"nsamples must be a positive integer, got {nsamples!r}")
        checks.step_total(nsamples, every)
        a = self._fast_state(x)
        X, st, maxres, rows = self._k_traj(a, t, float(dt), int(nsamples), int(every), self._p,
                                           self._mode, self.drift_tol, self.input_tol)
        if st or self._tracking:
            self._check_status(st, maxres, rows * every, float(t), float(dt), a)
        return X

    def advance_tangent(self, x, t: float, dt: float, nsteps: int, V) -> tuple[np.ndarray, np.ndarray]:
        """State and tangent vectors V (n, k) after ``nsteps`` steps.

        The tangent update is the exact Jacobian of the RK4 step (RK4 applied to the variational
        equations with the analytic Jacobian of the field); for projected constrained systems it is
        followed by the linearised projection, so the columns end in the physical tangent space
        (``project_tangent=False``: not).
        """
        t = checks.step_args(t, dt, nsteps)
        a = self._fast_state(x)
        try:
            Vm = np.ascontiguousarray(V, dtype=np.float64)
        except (TypeError, ValueError):
            raise TypeError(f"V must be a real array of shape ({self.dim}, k), got {V!r}") from None
        if Vm.ndim != 2 or Vm.shape[0] != self.dim or Vm.shape[1] < 1:
            raise ValueError(f"V must have shape ({self.dim}, k) with k >= 1, got shape {Vm.shape}")
        out, Vo, _R, _div, st, maxres, done = self._k_tan(a, float(t), float(dt), int(nsteps), 0, Vm,
                                                          self._p, self._mode, self.drift_tol,
                                                          self.input_tol, 0)
        if st or self._tracking:
            self._check_status(st, maxres, done, float(t), float(dt), a)
        return out, Vo

    def tangent_qr(self, x, t: float, dt: float, nsteps: int, nintervals: int, V, *,
                   physical: bool = False, scheme: str = "rk4"):
        """Benettin's loop in one compiled call (the optional fast path of :class:`analysis.System`).

        ``nintervals`` times: :meth:`advance_tangent` over ``nsteps`` steps of ``dt``; with
        ``physical`` (constrained systems) the orthogonal projection of the columns onto the
        physical tangent space at the interval's end (:meth:`tangent_basis` B: V <- B B^T V); then
        the QR factorisation V = Q R (modified Gram-Schmidt, diag R >= 0), V <- Q. Returns
        (x (n,), Q (n, k), R (nintervals, k, k), div (nintervals,)): the state and frame at the end,
        each interval's triangle, and :meth:`divergence` at each interval's end (1 / time unit).
        Equal to the Python loop of advance_tangent, tangent_basis and a QR with diag R >= 0 to
        round-off (tests/linkage/reduced/test_fast_path.py). ``scheme="dop853"``: the fixed-step
        8th-order Dormand-Prince step instead of RK4 (the tight accuracy class: a state error of
        1e-11 per 10 time units at dt ~ 0.05; :mod:`linkage.reduced.dop853_tangent`), a different
        orbit from :meth:`advance`'s.
        """
        t = checks.step_args(t, dt, nsteps)
        if not (isinstance(nintervals, (int, np.integer)) and nintervals >= 1):
            raise ValueError(f"nintervals must be a positive integer, got {nintervals!r}")
        if not isinstance(physical, (bool, np.bool_)):
            raise TypeError(f"physical must be True or False, got {physical!r}")
        checks.step_total(nintervals, nsteps)
        a = self._fast_state(x)
        try:
            Vm = np.ascontiguousarray(V, dtype=np.float64)
        except (TypeError, ValueError):
            raise TypeError(f"V must be a real array of shape ({self.dim}, k), got {V!r}") from None
        if Vm.ndim != 2 or Vm.shape[0] != self.dim or not 1 <= Vm.shape[1] <= self.dim:
            raise ValueError(f"V must have shape ({self.dim}, k) with 1 <= k <= {self.dim}, got "
                             f"shape {Vm.shape}")
        if scheme not in ("rk4", "dop853"):
            raise ValueError(f"scheme must be 'rk4' or 'dop853', got {scheme!r}")
        kern = self._k_tan if scheme == "rk4" else self._k_tan8
        out, Q, R, div, st, maxres, done = kern(a, float(t), float(dt), int(nsteps), int(nintervals), Vm,
                                                self._p, self._mode, self.drift_tol, self.input_tol,
                                                int(physical))
        if st or self._tracking:
            self._check_status(st, maxres, done, float(t), float(dt), a)
        return out, Q, R, div

    def tangent_basis(self, x) -> np.ndarray:
        """(n, p) orthonormal basis of the physical tangent space at x.

        Constrained systems: the perturbations (d theta, d w) with grad C . d theta = 0 and
        (Hess C w) . d theta + grad C . d w = 0 (they keep C and C_dot zero), p = 4. Else identity.
        """
        a = self._state(x)
        if not self.constrained:
            return np.eye(self.dim)
        _C, _Cd, g, H, _lam = self._k_cv(a[None, :], self._p)
        return closure_tangent_basis(g[0], H[0], a[3:6])

    def observe(self, X, t=None) -> dict[str, np.ndarray]:
        """Observables of states X (m, n) (or one state (n,)) at times t (m,).

        Keys: ``W`` kinetic energy sum(theta_dot^2)/2 (circuits: sum(u^2)/2), ``G`` = sum cos(theta),
        ``cos_theta1``, ``theta_dot1``; constrained systems ``residual`` = max(|C|, |C_dot|) and
        ``Lambda`` (the multiplier); circuits ``u1`` and ``w``.
        """
        Xa = checks.state_rows(X, self.dim)
        v = Xa[:, 3:6]
        out = {
            "W": 0.5 * np.einsum("ij,ij->i", v, v),
            "G": np.cos(Xa[:, :3]).sum(axis=1),
            "cos_theta1": np.cos(Xa[:, 0]),
            "theta_dot1": Xa[:, 3].copy(),
        }
        if self.constrained:
            C, Cd, _g, _H, lam = self._k_cv(np.ascontiguousarray(Xa), self._p)
            out["residual"] = np.maximum(np.abs(C), np.abs(Cd))
            out["Lambda"] = lam
        return out

    # ------------------------------------------------------------------ extras

    def residual(self, x) -> float:
        """max(|C|, |C_dot|) at state x (0 for unconstrained systems); C = G or F."""
        a = self._state(x)
        if not self.constrained:
            return 0.0
        C, Cd, _g, _H, _lam = self._k_cv(a[None, :], self._p)
        return float(max(abs(C[0]), abs(Cd[0])))

    def project(self, x) -> np.ndarray:
        """X projected onto the constraint (angles by Newton along grad C, then the velocity)."""
        a = self._state(x)
        if not self.constrained:
            return a
        out, it = self._k_proj(a, self._p)
        if it > MAXIT or not np.all(np.isfinite(out)):
            raise ValueError(f"{self.name}: cannot project x = {a} onto the constraint (Newton did not "
                             f"converge); start closer to the surface, e.g. from initial_state(seed)")
        return out

    def multiplier(self, x) -> float:
        """The Lagrange multiplier Lambda at state x (constrained systems)."""
        if not self.constrained:
            raise TypeError(f"{self.name} has no constraint and no multiplier")
        a = self._state(x)
        return float(self._k_cv(a[None, :], self._p)[4][0])

    def vector_field(self, x, t: float = 0.0) -> np.ndarray:
        """dx/dt at (x, t), shape (n,)."""
        a = self._state(x)
        return self._k_fj(float(t), a, self._p)[0]

    def jacobian(self, x, t: float = 0.0) -> np.ndarray:
        """The analytic Jacobian of the vector field at (x, t), shape (n, n)."""
        a = self._state(x)
        return self._k_fj(float(t), a, self._p)[1]

    def divergence(self, x, t: float = 0.0) -> float:
        """Trace of the Jacobian of the vector field at (x, t) (1 / time unit).

        For the constrained systems this is the 6-D field's: in coordinates (manifold, C, C_dot) its
        Jacobian is block-triangular with the nilpotent block [[0, 1], [0, 0]] (C_ddot = 0
        identically), so its time average is the sum of the four physical exponents.
        """
        return float(np.trace(self.jacobian(x, t)))

    def solve(self, x, t_eval, *, t0: float = 0.0, rtol: float = 1e-10, atol: float = 1e-12,
              h0: float | None = None, max_steps: int = 100_000_000) -> tuple[np.ndarray, dict]:
        """Adaptive integration (DOP853 with error control, projection after each accepted step).

        For long runs at a prescribed accuracy. Returns (X (m, n) at the increasing times
        ``t_eval`` >= t0, stats dict with ``accepted``, ``rejected``, ``nfev``).
        """
        a = self._entry_state(x)
        te = np.ascontiguousarray(np.atleast_1d(np.asarray(t_eval, dtype=np.float64)))
        if te.ndim != 1 or te.size == 0 or not np.all(np.isfinite(te)) or np.any(np.diff(te) < 0) \
                or te[0] < t0:
            raise ValueError(f"t_eval must be a non-empty increasing finite array of times >= t0={t0}")
        for nm, v in (("rtol", rtol), ("atol", atol)):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"{nm} must be a positive finite number, got {v!r}")
        if h0 is None:
            h0 = self.default_dt * (rtol / 1e-10) ** (1 / 8) * 4.0
        X, st, maxres, acc, rej, rows = self._k_dop(
            a, float(t0), te, self._p, self._mode, self.drift_tol, float(rtol), float(atol), float(h0),
            int(max_steps), *TABLES)
        if st == MAXSTEPS:
            raise ValueError(f"{self.name}: max_steps={max_steps} reached at sample {rows}/{te.size}")
        self._check_status(st, maxres, acc, float(t0), 0.0, X[:rows])
        return X, {"accepted": int(acc), "rejected": int(rej), "nfev": int(13 * (acc + rej) + 1)}

