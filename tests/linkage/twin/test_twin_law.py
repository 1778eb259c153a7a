"""The torque laws (15) and (18) inside the engine: the identity behind (15), applied forces, references."""

from __future__ import annotations

import itertools

import mujoco
import numpy as np
import pytest

from linkage.twin import TwinParams, build_model, make_twin
from linkage.twin import builder as B
from linkage.twin import reference as ref
from linkage.twin import state as st


def test_quartic_identity_over_axes_and_body_diagonals():
    """|v|^4 = (2/3) sum_axes (e.v)^4 + (3/4) sum_diagonals (d.v)^4, d = (+-1, +-1, 1)/sqrt(3)."""
    rng = np.random.default_rng(0)
    D = np.array([[s1, s2, 1.0] for s1, s2 in itertools.product((1, -1), repeat=2)]) / np.sqrt(3)
    for v in rng.normal(size=(50, 3)) * rng.uniform(0.01, 10, (50, 1)):
        lhs = (v @ v) ** 2
        rhs = (2 / 3) * np.sum(v ** 4) + (3 / 4) * np.sum((D @ v) ** 4)
        assert rhs == pytest.approx(lhs, rel=1e-13)
    # and it fails with other weights (the test can fail)
    v = np.array([1.0, 0.3, -0.2])
    assert (0.5 * np.sum(v ** 4) + 0.75 * np.sum((D @ v) ** 4)) != pytest.approx((v @ v) ** 2, rel=1e-6)


@pytest.mark.parametrize("torque", ["self", "energy", "none"])
def test_coefficients_reproduce_the_law(torque):
    """-(a w + c w^3) per axle plus the diagonal tendons' -c_t (D.w)^3 D is the paper's law."""
    rng = np.random.default_rng(1)
    mu, nu = 0.37, 1.9
    motor, tendon = B.law_coefficients(torque, mu, nu)
    Dm = np.array([[s1, s2, 1.0] for s1, s2 in B.DIAGONALS.values()])
    for w in rng.normal(size=(20, 3)):
        f = -(motor[0] * w + motor[1] * w * np.abs(w) + motor[2] * w ** 3)
        Lt = Dm @ w
        f = f - Dm.T @ (tendon[0] * Lt + tendon[1] * Lt * np.abs(Lt) + tendon[2] * Lt ** 3)
        np.testing.assert_allclose(f, ref.law_torque(torque, mu, nu, w), rtol=1e-13, atol=1e-15)


@pytest.mark.parametrize("torque, mu, nu", [("self", 0.06, 1.5), ("energy", 0.12, 1.5), ("self", -0.3, 0.2),
                                            ("energy", 0.75, 0.0), ("none", 0.0, 1.5)])
def test_engine_applies_the_law_at_random_states(torque, mu, nu):
    """The engine's damping force (qfrc_damper) on the axles is the law; nothing on the rod joints."""
    m = build_model(TwinParams(torque=torque, mu=mu, nu=nu))
    d = mujoco.MjData(m)
    rng = np.random.default_rng(2)
    for _ in range(20):
        d.qpos[:] = rng.uniform(-4, 4, 6)
        d.qvel[:] = rng.normal(size=6) * rng.uniform(0.01, 3)
        mujoco.mj_forward(m, d)
        w = d.qvel[st.THETA_IDX]
        np.testing.assert_allclose(d.qfrc_damper[st.THETA_IDX], ref.law_torque(torque, mu, nu, w),
                                   rtol=1e-12, atol=1e-16)
        assert np.all(d.qfrc_damper[st.PSI_IDX] == 0.0)
        assert np.all(d.qfrc_actuator == 0.0)  # the motors' inputs (ctrl) are free for the user


def test_law_sign_self_excites_and_saturates():
    """Mu > 0 is negative damping: a slow disk speeds up; fast disks are braked (M = (mu - nu w^2) w)."""
    m = build_model(TwinParams(torque="self", mu=0.06, nu=1.5))
    d = mujoco.MjData(m)
    d.qvel[st.THETA_IDX] = [0.1, 0.0, 0.0]
    mujoco.mj_forward(m, d)
    assert d.qfrc_damper[0] > 0  # accelerating, below sqrt(mu / nu) = 0.2
    d.qvel[st.THETA_IDX] = [0.3, 0.0, 0.0]
    mujoco.mj_forward(m, d)
    assert d.qfrc_damper[0] < 0


def test_damper_flag_removes_the_law():
    """The bare engine (mjDSBL_DAMPER) is the same model without the law: the benchmark's baseline."""
    m = build_model(TwinParams(torque="energy"))
    d = mujoco.MjData(m)
    d.qvel[:] = 0.4
    m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_DAMPER
    mujoco.mj_forward(m, d)
    assert np.all(d.qfrc_damper == 0.0)


def _start(torque: str) -> tuple[np.ndarray, np.ndarray]:
    s = make_twin(torque="none")
    x = s.initial_state(4)
    x = s.project(np.concatenate([x[:3], x[3:] * 30]))  # |theta_dot| = 0.3: the law is nonlinear there
    return s.full_state(x)


@pytest.mark.parametrize("torque, mu, nu", [("self", 0.06, 1.5), ("energy", 0.12, 1.5)])
def test_in_engine_law_equals_python_callback_reference_rk4(torque, mu, nu):
    """With RK4 the law is re-evaluated at every stage: same as a Python mjcb_passive callback."""
    q, v = _start(torque)
    law = build_model(TwinParams(torque=torque, mu=mu, nu=nu))
    bare = build_model(TwinParams(torque="none"))
    d1, d2 = mujoco.MjData(law), mujoco.MjData(bare)
    for d in (d1, d2):
        d.qpos[:], d.qvel[:] = q, v
    mujoco.mj_step(law, d1, nstep=1500)
    with ref.passive_callback(torque, mu, nu):
        mujoco.mj_step(bare, d2, nstep=1500)
    assert np.abs(d1.qvel - v).max() > 1e-3  # it moved
    np.testing.assert_allclose(d1.qpos, d2.qpos, rtol=0, atol=1e-12)
    np.testing.assert_allclose(d1.qvel, d2.qvel, rtol=0, atol=1e-11)
    # and differs from the bare model without the law (the comparison can fail)
    d3 = mujoco.MjData(bare)
    d3.qpos[:], d3.qvel[:] = q, v
    mujoco.mj_step(bare, d3, nstep=1500)
    assert np.abs(d3.qvel - d1.qvel).max() > 1e-4


@pytest.mark.parametrize("torque, mu, nu", [("self", 0.06, 1.5), ("energy", 0.12, 1.5)])
def test_in_engine_law_equals_python_loop_controller_euler(torque, mu, nu):
    """Explicit Euler in velocity (eulerdamp off): a Python loop writing qfrc_applied is the same step."""
    q, v = _start(torque)
    law = build_model(TwinParams(torque=torque, mu=mu, nu=nu, integrator="Euler"))
    bare = build_model(TwinParams(torque="none", integrator="Euler"))
    for m in (law, bare):
        m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_EULERDAMP
    d1, d2 = mujoco.MjData(law), mujoco.MjData(bare)
    for d in (d1, d2):
        d.qpos[:], d.qvel[:] = q, v
    mujoco.mj_step(law, d1, nstep=1500)
    ref.python_loop(bare, d2, 1500, torque, mu, nu)
    np.testing.assert_allclose(d1.qpos, d2.qpos, rtol=0, atol=1e-12)
    np.testing.assert_allclose(d1.qvel, d2.qvel, rtol=0, atol=1e-11)
