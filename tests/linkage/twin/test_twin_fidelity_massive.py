"""Constraint fidelity of the twin against its exact counterpart, the massive-rod model: the engine's soft closure and stepping alone.

Both models have the same rods (mass, radius, J = m (R^2/12 + a^2/4)), disks, r, R, torque law and
gains, and start from the same disk state (lifted into the twin with the closure at its steady
stretch, linkage.twin.stretched_lift). The reference is the massive model at dt = 1e-3 (converged
to 5e-14 in theta over 10 time units). Distances: max over the samples (every 0.05 time units) of
|d theta| (rad, wrapped), and of the velocity difference split into its part tangent to the
closure surface and its part along grad F.
"""

from __future__ import annotations

import numpy as np
import pytest

from linkage.reduced import make_reduced
from linkage.reduced.massive import make_massive
from linkage.twin import make_twin, stretched_lift
from linkage.twin import state as st

T = 10.0
SAMPLE = 0.05
#: Mechanism and law keywords shared by both models, by case.
SELF = {"torque": "self", "mu": 0.06, "nu": 1.5}
ENERGY = {"torque": "energy", "mu": 0.12, "nu": 1.5}
HEAVY = {"torque": "self", "mu": 0.06, "nu": 1.5, "r": 0.2, "rod_mass": 0.05, "rod_radius": 0.02,
         "disk_inertia": 0.8}
LIGHT = {"torque": "self", "mu": 0.06, "nu": 1.5, "rod_mass": 1e-3}


def _attractor(kw: dict, seed: int = 0) -> np.ndarray:
    """A state (6,) on the law's attractor: the exact model after 200 time units, projected for ``massive``."""
    e = make_reduced("exact", **{k: kw[k] for k in ("torque", "mu", "nu", "r") if k in kw})
    x = e.advance(e.initial_state(seed), 0.0, 0.01, 20_000)
    return make_massive(**kw).project(x)


def _massive(kw: dict, x0: np.ndarray, dt: float = 1e-3) -> np.ndarray:
    m = make_massive(**kw)
    every = round(SAMPLE / dt)
    return m.trajectory(x0, 0.0, dt, round(T / SAMPLE), every)


def _twin(kw: dict, x0: np.ndarray, **engine) -> np.ndarray:
    tw = make_twin(full_state=True, **kw, **engine)
    every = round(SAMPLE / tw.timestep)
    Z = tw.trajectory(stretched_lift(tw, x0), 0.0, tw.timestep, round(T / SAMPLE), every)
    return st.disk_state(*tw.to_engine_batch(Z))


def _distances(X: np.ndarray, Xm: np.ndarray, kw: dict) -> dict[str, float]:
    """Max |d theta|, max tangential and normal |d theta_dot| of the twin's states X against Xm (m, 6)."""
    m = make_massive(**kw)
    d = X - Xm
    d[:, :3] = (d[:, :3] + np.pi) % (2 * np.pi) - np.pi
    tan, nrm = [], []
    for x, dw in zip(Xm, d[:, 3:]):
        g = m.dynamics(x)["grad_F"]
        n = g / np.linalg.norm(g)
        nrm.append(abs(dw @ n))
        tan.append(np.linalg.norm(dw - (dw @ n) * n))
    return {"theta": float(np.abs(d[:, :3]).max()), "w_tangential": max(tan), "w_normal": max(nrm)}


def test_calibrated_twin_at_dt_1e_4_is_the_massive_model_to_1e_10():
    """Law (18) on its attractor, rod mass 0.01.

    Measured: |d theta| 1.2e-12 (twin against exact, the
    rods' inertia: 4.3e-5); the tangential velocity 1.3e-12; the velocity along grad F 1.4e-8, the
    twin's own velocity-level closure defect (max |F_dot| 6.4e-10; both halve with the engine step).
    """
    x0 = _attractor(SELF)
    Xm = _massive(SELF, x0)
    X = _twin(SELF, x0, regularizer="calibrated", dt=1e-4)
    d = _distances(X, Xm, SELF)
    assert d["theta"] <= 1e-10, d
    assert d["w_tangential"] <= 1e-10, d
    assert d["w_normal"] <= 5e-8, d
    Xe = make_reduced("exact", **SELF).trajectory(x0, 0.0, 1e-3, round(T / SAMPLE), round(SAMPLE / 1e-3))
    to_exact = _distances(X, Xe, SELF)["theta"]
    assert to_exact > 1e4 * d["theta"]                # the massive model explains the twin-exact gap


def test_shipped_twin_is_the_massive_model_to_2e_7():
    """The defaults (dt 1e-3, MuJoCo's regulariser): measured |d theta| 8.6e-8 (plain lift: 9.7e-8)."""
    x0 = _attractor(SELF)
    d = _distances(_twin(SELF, x0), _massive(SELF, x0), SELF)
    assert d["theta"] <= 2e-7, d


@pytest.mark.slow
@pytest.mark.parametrize("kw, shipped", [(ENERGY, 2e-7), (HEAVY, 2e-7), (LIGHT, None)],
                         ids=["energy", "heavy-rods-r0.2-I0.8", "rod-mass-1e-3"])
def test_calibrated_twin_is_the_massive_model_to_1e_10_for_other_laws_and_mechanisms(kw, shipped):
    """Other laws and mechanisms: calibrated to 1e-10, shipped to 2e-7 where bounded.

    Measured |d theta|, calibrated dt 1e-4 / shipped: energy law 1.2e-12 / 1.05e-7; r 0.2, rod mass
    0.05, radius 0.02, disk inertia 0.8: 1.5e-12 / 3.0e-9; rod mass 1e-3: 1.2e-12 / 8.6e-7 (MuJoCo's
    regulariser grows as 1 / rod mass, docs/twin.md; not bounded here).
    """
    x0 = _attractor(kw)
    Xm = _massive(kw, x0)
    d = _distances(_twin(kw, x0, regularizer="calibrated", dt=1e-4), Xm, kw)
    assert d["theta"] <= 1e-10 and d["w_tangential"] <= 1e-10, d
    if shipped is not None:
        assert _distances(_twin(kw, x0), Xm, kw)["theta"] <= shipped


@pytest.mark.slow
def test_conservative_flow_at_W_0_3_needs_the_engine_step_5e_5():
    """Without torque at W = 0.3 the engine step 5e-5 holds 1e-10.

    Without torque at W = 0.3 (speeds 3x those of the attractors, accelerations 10x; the flow's
    largest exponent ~0.4-0.5 amplifies ~50x over 10 time units): measured 7.7e-10 at dt = 1e-4
    (7.0e-11 at t = 5), 6.3e-11 at dt = 5e-5.
    """
    kw = {"torque": "none"}
    m = make_massive(torque="none", W=0.3)
    x0 = m.initial_state(3)
    Xm = _massive(kw, x0, dt=5e-4)
    coarse = _distances(_twin(kw, x0, regularizer="calibrated", dt=1e-4), Xm, kw)["theta"]
    fine = _distances(_twin(kw, x0, regularizer="calibrated", dt=5e-5), Xm, kw)["theta"]
    assert fine <= 1e-10 and coarse <= 2e-9, (coarse, fine)
    assert fine < 0.2 * coarse


@pytest.mark.slow
def test_the_remaining_difference_is_the_engine_stepping_its_stiff_closure():
    """The remaining difference is the engine stepping its stiff closure.

    Law (18), calibrated: at a fixed closure time constant 2e-4 the difference falls 6x when the
    engine step halves (1.23e-12 at 1e-4, 2.0e-13 at 5e-5); at dt 1e-4 a softer closure is first
    better (7.0e-13 at 4e-4), then its compliance (~tau^2) dominates (3.1e-12 at 1e-3).
    """
    x0 = _attractor(SELF)
    Xm = _massive(SELF, x0, dt=5e-4)

    def dist(dt, tau):
        return _distances(_twin(SELF, x0, regularizer="calibrated", dt=dt, solref=(tau, 1.0)), Xm,
                          SELF)["theta"]

    d_1e4, d_5e5 = dist(1e-4, 2e-4), dist(5e-5, 2e-4)
    assert d_5e5 < 0.3 * d_1e4, (d_1e4, d_5e5)
    d_soft, d_softer = dist(1e-4, 4e-4), dist(1e-4, 1e-3)
    assert d_soft < d_1e4 < d_softer, (d_soft, d_1e4, d_softer)
    assert 3 < d_softer / d_soft < 10                 # measured 4.5; (1e-3 / 4e-4)^2 = 6.25
