"""The soft loop closure as MuJoCo solves it: mode rates, steady residual, calibrated regulariser."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from scipy.optimize import curve_fit

from linkage.compare.common import attractor_point, place_state
from linkage.registry import make_system
from linkage.twin import closure_modes, make_twin, steady_residual, to_xml
from linkage.twin import state as st
from linkage.twin.builder import TwinParams
from linkage.twin.closure import _forward, _linearise, _rows, modes_at


def _live_rows(m, q, v):
    return _rows(m, _forward(m, q, v))


@pytest.mark.parametrize("regularizer", ["mujoco", "calibrated"])
def test_slowest_closure_mode_decays_and_rings_at_the_predicted_rate(regularizer):
    tau = 0.02
    tw = make_twin(torque="none", rod_mass=0.01, dt=1e-4, solref=(tau, 1.0), regularizer=regularizer)
    m = tw.model
    q0, _v = tw.full_state(tw.initial_state(0))
    v0 = np.zeros(m.nv)
    modes = modes_at(m, q0, v0)
    rows, J, MiJt, A = _linearise(m, _forward(m, q0, v0))
    _w, U = np.linalg.eigh(A)
    u = U[:, 0]                                    # the slowest (disk-coupled) closure direction
    dq = MiJt @ u
    d = mujoco.MjData(m)
    dq *= 1e-6 / np.linalg.norm(J @ dq)
    mujoco.mj_resetData(m, d)
    d.qpos[:] = q0 + dq
    t, y = [], []
    for _ in range(3000):
        mujoco.mj_step(m, d)
        t.append(d.time)
        y.append(u @ d.efc_pos[rows])
    t, y = np.array(t), np.array(y)
    s = modes.slowest_rate
    if regularizer == "mujoco":
        assert modes.impedance[0] < 0.8 < modes.impedance[1]   # far below solimp's 0.9999
        f = lambda tt, a, sr, si, ph: a * np.exp(sr * tt) * np.cos(si * tt + ph)  # noqa: E731
        popt, _ = curve_fit(f, t, y, p0=[1e-6, s.real, abs(s.imag), 0.0])
        assert popt[1] == pytest.approx(s.real, rel=1e-2)
        assert abs(popt[2]) == pytest.approx(abs(s.imag), rel=1e-2)
        dd = modes.impedance[0]                                # rates (-d +- i sqrt(d - d^2)) / tau
        assert s.real == pytest.approx(-dd / tau, rel=1e-3)
        assert abs(s.imag) == pytest.approx(np.sqrt(dd - dd * dd) / tau, rel=1e-3)
    else:
        assert modes.impedance[0] >= modes.nominal_impedance * (1 - 1e-9)
        # critically damped: (a + b t) e^{-t/tau}
        g = lambda tt, a, b, sr: (a + b * tt) * np.exp(sr * tt)  # noqa: E731
        popt, _ = curve_fit(g, t, y, p0=[1e-6, 0.0, -1.0 / tau],
                            bounds=([-1.0, -1.0, -10.0 / tau], [1.0, 1.0, -0.1 / tau]))
        assert popt[2] == pytest.approx(-1.0 / tau, rel=1e-2) and s.real == pytest.approx(-1.0 / tau, rel=1e-2)


def _run(tw, x0, T):
    m = tw.model
    d = mujoco.MjData(m)
    q, v = tw.full_state(x0)
    d.qpos[:] = q
    d.qvel[:] = v
    for _ in range(round(T / m.opt.timestep)):
        mujoco.mj_step(m, d)
    return m, d


def test_steady_residual_is_the_residual_the_closure_settles_in():
    tau, r = 0.02, 0.1
    x0 = place_state(attractor_point("energy", 0.12, 1.5), r)
    tw = make_twin(torque="energy", rod_mass=1e-3, dt=5e-4, solref=(tau, 1.0), full_state=True)
    m = tw.model
    d = mujoco.MjData(m)
    q, v = tw.to_engine(tw.lift(x0))
    d.qpos[:] = q
    d.qvel[:] = v
    for _ in range(round(1.0 / m.opt.timestep)):              # 1 time unit: 12 decay times of the slow mode
        mujoco.mj_step(m, d)
    mujoco.mj_forward(m, d)
    rows, _J = _live_rows(m, d.qpos, d.qvel)
    measured = d.efc_pos[rows]
    predicted = steady_residual(tw, tw.from_engine(d.qpos.copy(), d.qvel.copy()))
    assert np.max(np.abs(measured)) > 1e-6                   # O(tau^2) and resolved
    np.testing.assert_allclose(measured, predicted, rtol=0.05, atol=0.02 * np.max(np.abs(measured)))


def test_calibrated_regularizer_removes_the_leak_and_brings_the_twin_to_its_rod_mass_floor():
    r, T = 0.1, 2.0
    x0 = place_state(attractor_point("self", 0.06, 1.5), r)
    ex = make_system("exact", torque="self", r=r)
    xe = ex.advance(x0, 0.0, 0.001, round(T / 0.001))
    out = {}
    for reg in ("mujoco", "calibrated"):
        tw = make_twin(torque="self", rod_mass=1e-3, dt=5e-4, solref=(0.04, 1.0), regularizer=reg)
        m, d = _run(tw, x0, T)
        rows, _J = _live_rows(m, d.qpos, d.qvel)
        dx = st.disk_state(d.qpos, d.qvel) - xe
        dx[:3] = (dx[:3] + np.pi) % (2 * np.pi) - np.pi
        out[reg] = (np.max(np.abs(d.efc_pos[rows])), np.linalg.norm(dx))
    assert out["calibrated"][0] < 1e-2 * out["mujoco"][0]
    assert out["calibrated"][1] < 0.1 * out["mujoco"][1]


def test_calibration_keeps_the_mjcf_and_refuses_unknown_regularizers():
    assert to_xml(TwinParams(regularizer="calibrated")) == to_xml(TwinParams())
    with pytest.raises(ValueError, match="regularizer must be"):
        TwinParams(regularizer="exact")
    with pytest.raises(TypeError, match="twin system"):
        closure_modes(make_system("hinge"))
    cm = closure_modes(make_twin())                         # the defaults: solimp asks 0.9999
    s = cm.summary()
    assert 0.5 < s["impedance"][0] < 0.9 and s["nominal_impedance"] == pytest.approx(0.9999)
    assert s["slowest_damping_ratio"] == pytest.approx(np.sqrt(s["impedance"][0]), rel=1e-3)


def test_stretched_lift_starts_the_closure_settled_and_removes_the_start_up_kick():
    from linkage.twin.closure import stretched_lift

    r, tau = 0.1, 0.02
    x0 = place_state(attractor_point("energy", 0.12, 1.5), r)
    tw = make_twin(torque="energy", rod_mass=1e-3, dt=5e-4, solref=(tau, 1.0), full_state=True)
    xe = make_system("exact", torque="energy", r=r).advance(x0, 0.0, 5e-4, 100)   # t = 0.05: the kick's peak
    z_plain, z_str = tw.lift(x0), stretched_lift(tw, x0)
    q, v = tw.to_engine(z_str)
    rows, _J = _live_rows(tw.model, q, v)
    d = mujoco.MjData(tw.model)
    d.qpos[:] = q
    mujoco.mj_forward(tw.model, d)
    np.testing.assert_allclose(d.efc_pos[rows], steady_residual(tw, z_plain), rtol=1e-3, atol=1e-12)
    assert np.max(np.abs(z_str[:6] - z_plain[:6])) < 1e-4          # a change of O(tau^2)
    dist = {}
    for name, z in (("plain", z_plain), ("stretched", z_str)):
        xd = st.disk_state(*tw.to_engine(tw.advance(z, 0.0, 5e-4, 100)))
        dx = xd - xe
        dx[:3] = (dx[:3] + np.pi) % (2 * np.pi) - np.pi
        dist[name] = np.linalg.norm(dx)
    assert dist["stretched"] < 0.2 * dist["plain"]
    with pytest.raises(TypeError, match="full_state=True"):
        stretched_lift(make_twin(), x0)
