"""The twin's soft loop closure as MuJoCo solves it: closure modes, their impedance and rates, calibration.

MuJoCo 4 solves each closure row (two ``connect`` constraints, 4 live rows in the plane) with the
constrained acceleration (MuJoCo docs, Computation, "Soft constraints")::

    a_c = A (A + R)^-1 a_ref + R (A + R)^-1 a_u,     a_ref = -B (J v) - K r,

where A = J M^-1 J^T is the constraint-space inverse inertia, a_u the unconstrained acceleration
(including J_dot v, which MuJoCo computes for connect constraints), K and B the stiffness and damping
of ``solref`` and R = (1 - d)/d * A_hat the regulariser, with d the ``solimp`` impedance and A_hat
MuJoCo's *diagonal approximation* of A, built from each body's inverse weight at ``qpos0``. In the
linkage A_hat is dominated by the light rods (A_hat ~ 1/m_rod ~ 10^2..10^3), while the closure mode
that moves the disks through their pins has A_min ~ r^2 / I_disk (about 0.01 at r = 0.1): there R is
not small against A and that mode's effective impedance d_eff = A_min / (A_min + R) is far below the
nominal d (0.5-0.77 at the defaults, 0.16 with rods of mass 0.001). The mode is then underdamped, with
rates (-d_eff +- i sqrt(d_eff - d_eff^2)) / tau at dampratio 1, and the unconstrained acceleration
leaks into it: in steady motion the residual settles at r* = (1 - d_eff)/d_eff * a_u / K, O(tau^2).

:func:`closure_modes` computes these quantities at a state; :func:`steady_residual` the residual r*;
:func:`calibrate_regularizer` rescales the rods' inverse weights so that A_hat = A_min at the
keyframe, which gives every closure mode at least the nominal impedance (``TwinParams(regularizer=
"calibrated")``). Shapes: 4 closure rows (x, y of ``close2`` and ``close3``); units: lengths in the
disk-circle radius, time in the model's time unit.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import mujoco
import numpy as np


@dataclasses.dataclass(frozen=True)
class ClosureModes:
    """The loop closure linearised at one engine state (4 live closure rows).

    inverse_inertia : (4,) eigenvalues of A = J M^-1 J^T, ascending (1 / mass). regularizer : (4,)
    MuJoCo's R of the rows (same units). impedance : (4,) effective impedance of each closure mode,
    the eigenvalues of A (A + R)^-1, ascending, in (0, 1). nominal_impedance : the impedance d of
    ``solimp`` at the current residual. stiffness, damping : (4,) K and B of the rows (1/time^2,
    1/time). rates : (8,) complex eigenvalues (1/time) of the free closure dynamics
    r_ddot = -E (B r_dot + K r), E = A (A + R)^-1, sorted by real part (slowest decay last).
    residual : (4,) the rows' current residual (length).
    """

    inverse_inertia: np.ndarray
    regularizer: np.ndarray
    impedance: np.ndarray
    nominal_impedance: float
    stiffness: np.ndarray
    damping: np.ndarray
    rates: np.ndarray
    residual: np.ndarray

    @property
    def slowest_rate(self) -> complex:
        """The closure eigenvalue of largest real part (the slowest-decaying closure motion, 1/time)."""
        return complex(self.rates[-1])

    def summary(self) -> dict[str, Any]:
        """JSON-serialisable summary: impedances, the slowest rate, its damping ratio and time constant."""
        s = self.slowest_rate
        zeta = -s.real / abs(s) if abs(s) > 0 else 1.0
        return {"impedance": [float(v) for v in self.impedance],
                "nominal_impedance": float(self.nominal_impedance),
                "inverse_inertia": [float(v) for v in self.inverse_inertia],
                "regularizer": [float(v) for v in self.regularizer],
                "slowest_rate": [s.real, s.imag], "slowest_damping_ratio": float(zeta),
                "slowest_time_constant": float(-1.0 / s.real) if s.real < 0 else float("inf")}


def _rows(m: mujoco.MjModel, d: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
    """Indices of the live equality rows (those with a nonzero Jacobian) and their dense J (4, nv)."""
    rows = np.flatnonzero(d.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY)
    if mujoco.mj_isSparse(m):
        J = np.zeros((d.nefc, m.nv))
        mujoco.mju_sparse2dense(J, d.efc_J, d.efc_J_rownnz, d.efc_J_rowadr, d.efc_J_colind)
    else:
        J = np.asarray(d.efc_J).reshape(d.nefc, m.nv)
    J = J[rows]
    live = np.abs(J).sum(axis=1) > 0
    return rows[live], J[live]


def _forward(m: mujoco.MjModel, qpos: np.ndarray, qvel: np.ndarray) -> mujoco.MjData:
    d = mujoco.MjData(m)
    d.qpos[:] = qpos
    d.qvel[:] = qvel
    mujoco.mj_forward(m, d)
    return d


def _engine_state(system, x) -> tuple[mujoco.MjModel, np.ndarray, np.ndarray]:
    """(model, qpos (6,), qvel (6,)) of a twin system at x (disk state (6,) or full state (12,))."""
    model = getattr(system, "model", None)
    if not isinstance(model, mujoco.MjModel):
        raise TypeError(f"closure analysis needs a twin system (linkage.twin.make_twin), got {type(system).__name__}")
    if x is None:
        x = system.initial_state(0)
    if hasattr(system, "to_engine"):
        q, v = system.to_engine(x)
    else:
        q, v = system.full_state(x)
    return model, np.asarray(q, float), np.asarray(v, float)


def _linearise(m: mujoco.MjModel, d: mujoco.MjData) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(live rows, J (4, nv), M^-1 J^T (nv, 4), A = J M^-1 J^T (4, 4)) at the state of ``d`` (after mj_forward)."""
    rows, J = _rows(m, d)
    if rows.size == 0:
        raise ValueError("the model has no active equality constraint (is the loop closure disabled?)")
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    MiJt = np.linalg.solve(M, J.T)
    A = J @ MiJt
    return rows, J, MiJt, 0.5 * (A + A.T)


def modes_at(m: mujoco.MjModel, qpos: np.ndarray, qvel: np.ndarray) -> ClosureModes:
    """:class:`ClosureModes` of model ``m`` at the engine state (qpos (nq,), qvel (nv,))."""
    d = _forward(m, qpos, qvel)
    rows, _J, _MiJt, A = _linearise(m, d)
    R = np.array(d.efc_R[rows])
    K = np.array(d.efc_KBIP[rows, 0])
    B = np.array(d.efc_KBIP[rows, 1])
    E = A @ np.linalg.inv(A + np.diag(R))
    n = rows.size
    C = np.block([[np.zeros((n, n)), np.eye(n)], [-E * K[None, :], -E * B[None, :]]])
    rates = np.linalg.eigvals(C)
    rates = rates[np.argsort(rates.real, kind="stable")]
    imp = np.sort(np.linalg.eigvals(E).real)
    return ClosureModes(inverse_inertia=np.linalg.eigvalsh(A), regularizer=R, impedance=imp,
                        nominal_impedance=float(d.efc_KBIP[rows[0], 2]), stiffness=K, damping=B,
                        rates=rates, residual=np.array(d.efc_pos[rows]))


def closure_modes(system, x=None) -> ClosureModes:
    """:class:`ClosureModes` of a twin system (``make_twin(...)``) at the state x (default: initial_state(0)).

    x is a disk state (6,) for the default twin, the full 12-D state for ``full_state=True``.
    """
    model, q, v = _engine_state(system, x)
    return modes_at(model, q, v)


def _jdot_v(m: mujoco.MjModel, q: np.ndarray, v: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """J_dot v of the closure rows (4,): second difference of the residual along the velocity."""
    speed = float(np.max(np.abs(v)))
    if speed == 0.0:
        return np.zeros(rows.size)
    h = 1e-4 / speed
    r0 = _forward(m, q, v).efc_pos[rows]
    rp = _forward(m, q + h * v, v).efc_pos[rows]
    rm = _forward(m, q - h * v, v).efc_pos[rows]
    return (rp + rm - 2.0 * r0) / (h * h)


def steady_residual(system, x=None) -> np.ndarray:
    """The closure residual r* (4,) in which the soft closure holds the mechanism at state x (length units).

    Steady motion of the closure (r_ddot = 0, J v = 0) needs a_c = 0, i.e.
    E a_ref = -(I - E) a_u with E = A (A + R)^-1 and a_ref = -K r: r* = K^-1 E^-1 (I - E) a_u, where
    a_u = J M^-1 (tau - c) + J_dot v is the rod ends' relative acceleration without the closure. With
    a regulariser R -> 0 the residual vanishes; MuJoCo's own R makes it O(tau^2) (docs/twin.md).
    """
    model, q, v = _engine_state(system, x)
    d = _forward(model, q, v)
    rows, J, _MiJt, A = _linearise(model, d)
    R = np.diag(d.efc_R[rows])
    E = A @ np.linalg.inv(A + R)
    a_u = J @ d.qacc_smooth + _jdot_v(model, q, v, rows)
    a_ref = np.linalg.solve(E, -(np.eye(rows.size) - E) @ a_u)
    return -a_ref / d.efc_KBIP[rows, 0]


def calibrate_regularizer(m: mujoco.MjModel, qpos: np.ndarray) -> float:
    """Rescale the rods' translational inverse weights of model ``m`` in place; returns the factor.

    After it, MuJoCo's diagonal approximation A_hat of every closure row equals the smallest eigenvalue
    A_min of the true A = J M^-1 J^T at ``qpos`` (the keyframe), so the regulariser
    R = (1 - d)/d * A_hat gives the slowest closure mode the nominal impedance d and the others more:
    the closure then follows its solref. Only ``body_invweight0`` of the three rods changes (it enters
    nothing but the regulariser); an MJCF file cannot carry it, so apply it after every compile.
    """
    ids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, name) for name in ("rod1", "rod2", "rod3")]
    if min(ids) < 0:
        raise ValueError("calibrate_regularizer needs the twin model (bodies rod1, rod2, rod3)")
    modes = modes_at(m, qpos, np.zeros(m.nv))
    nominal = modes.nominal_impedance
    a_hat = modes.regularizer * nominal / (1.0 - nominal)
    factor = float(modes.inverse_inertia[0] / np.max(a_hat))
    if not (np.isfinite(factor) and factor > 0):
        raise ValueError(f"cannot calibrate the regulariser: the closure's smallest inverse inertia at the "
                         f"keyframe is {modes.inverse_inertia[0]!r} (a singular pose?); use regularizer='mujoco'")
    m.body_invweight0[ids, 0] *= factor
    return factor


def stretched_lift(system, x, *, iterations: int = 3) -> np.ndarray:
    """The full state (12,) of disk state x (6,) with the loop closure already at its steady stretch.

    The plain lift (``system.lift``) places the rods exactly (residual 0), but in steady motion the
    soft closure holds the residual r* of :func:`steady_residual`; started from 0, the slowest closure
    mode rings down from r* and kicks the disks by O(tau) (docs/compare.md). This lift moves the
    engine state by the smallest change in the mass metric that gives residual r* (``iterations``
    Newton steps) and keeps J v = 0. ``system`` must be ``make_twin(..., full_state=True)``.
    """
    if not hasattr(system, "to_engine"):
        raise TypeError("stretched_lift needs the 12-D twin: make_twin(..., full_state=True) "
                        "(the 6-D twin always starts from the plain lift)")
    m = system.model
    z = system.lift(x)
    target = steady_residual(system, z)
    q, v = system.to_engine(z)
    for _ in range(int(iterations)):      # Newton: the smallest step in the mass metric to residual r*
        d = _forward(m, q, v)
        rows, _J, MiJt, A = _linearise(m, d)
        q = q + MiJt @ np.linalg.solve(A, target - d.efc_pos[rows])
    _, J, MiJt, A = _linearise(m, _forward(m, q, v))
    v = v - MiJt @ np.linalg.solve(A, J @ v)
    return system.from_engine(q, v)
