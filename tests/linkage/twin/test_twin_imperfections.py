"""The twin's imperfections: zero is the ideal model, each one edits what it should and nothing else, physics of friction and motors, the imperfect closure."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from linkage.twin import builder as b
from linkage.twin import make_twin
from linkage.twin import state as st
from linkage.twin.imperfect import ImperfectTwinSystem, Mechanism
from linkage.twin.imperfections import FIELDS, Imperfections, TableTop, law_peak_torque

#: The compiled model's arrays that the builder sets (not the ones MuJoCo derives from them).
PRIMARY = ("body_pos", "body_quat", "body_mass", "body_inertia", "body_ipos", "body_iquat", "site_pos",
           "site_quat", "geom_size", "geom_pos", "geom_quat", "jnt_pos", "jnt_axis", "qpos0",
           "dof_frictionloss", "dof_damping", "dof_armature", "actuator_damping", "actuator_dampingpoly",
           "actuator_gainprm", "actuator_biasprm", "tendon_damping", "eq_data", "eq_solref", "eq_solimp",
           "key_qpos", "key_qvel")


def _model(imp=None, **kw) -> mujoco.MjModel:
    return b.build_model(b.TwinParams(imperfections=imp, **kw))


def _changes(m: mujoco.MjModel, ref: mujoco.MjModel) -> set[tuple[str, str]]:
    """(array, element name) pairs where ``m``'s primary arrays differ from ``ref``'s."""
    objs = {"body": mujoco.mjtObj.mjOBJ_BODY, "site": mujoco.mjtObj.mjOBJ_SITE, "geom": mujoco.mjtObj.mjOBJ_GEOM,
            "dof": mujoco.mjtObj.mjOBJ_DOF, "actuator": mujoco.mjtObj.mjOBJ_ACTUATOR,
            "jnt": mujoco.mjtObj.mjOBJ_JOINT, "tendon": mujoco.mjtObj.mjOBJ_TENDON}
    out = set()
    for name in PRIMARY:
        a, r = np.asarray(getattr(m, name)), np.asarray(getattr(ref, name))
        assert a.shape == r.shape, name
        if a.size == 0:
            continue
        a, r = a.reshape(a.shape[0], -1), r.reshape(r.shape[0], -1)
        for i in np.nonzero(np.any(a != r, axis=1))[0]:
            kind = name.split("_")[0]
            if kind == "dof":
                el = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, int(m.dof_jntid[i]))
            elif kind in objs:
                el = mujoco.mj_id2name(m, objs[kind], int(i))
            else:
                el = str(i)
            out.add((name, el))
    return out


def test_zero_imperfections_are_the_ideal_model():
    ideal = _model()
    zero = _model(Imperfections())
    assert b.TwinParams(imperfections=Imperfections()) == b.TwinParams()
    assert _changes(zero, ideal) == set()
    assert b.to_xml(b.TwinParams(imperfections={"axle_dx": 0.0})) == b.to_xml(b.TwinParams())


@pytest.mark.parametrize("torque", ["self", "energy"])
def test_each_imperfection_changes_what_it_should_and_nothing_else(torque):
    # disk 2 only (index 1), one field at a time
    expect = {
        "axle_dx": {("body_pos", "disk2")},
        "axle_dy": {("body_pos", "disk2")},
        "pin_radius_dev": {("site_pos", "P2"), ("body_pos", "rod2")},
        "rod_length_dev": {("body_inertia", "rod2"), ("body_ipos", "rod2"), ("site_pos", "end2"),
                           ("geom_size", "rod2_bar"), ("geom_pos", "rod2_bar")},
        "disk_inertia_dev": {("body_inertia", "disk2")},
        "rod_mass_dev": {("body_mass", "rod2"), ("body_inertia", "rod2")},
        "axle_friction": {("dof_frictionloss", "theta2")},
        "axle_damping": {("dof_damping", "theta2")},
        "pin_friction": {("dof_frictionloss", "psi2")},
        "pin_damping": {("dof_damping", "psi2")},
        "mu_dev": {("actuator_damping", "motor2")},
        "nu_dev": {("actuator_dampingpoly", "motor2")},
    }
    assert set(expect) == set(FIELDS)
    ideal = _model(torque=torque)
    for field in FIELDS:
        imp = Imperfections(**{field: (0.0, 0.01, 0.0)})
        got = _changes(_model(imp, torque=torque), ideal)
        assert got == expect[field], field


def test_motor_spread_gives_each_motor_its_own_law():
    # law (18) per motor: torque mu_k w - nu_k w^3 on axle k (MuJoCo puts actuator damping in qfrc_damper)
    mu, nu = 0.06, 1.5
    imp = Imperfections(mu_dev=(0.1, -0.2, 0.0), nu_dev=(0.0, 0.3, -0.1))
    m = _model(imp, torque="self", mu=mu, nu=nu)
    d = mujoco.MjData(m)
    d.qpos[:] = m.key(b.KEYFRAME).qpos
    w = np.array([0.3, -0.2, 0.25])
    d.qvel[st.THETA_IDX] = w
    mujoco.mj_forward(m, d)
    mu_k = mu * (1 + np.array(imp.mu_dev))
    nu_k = nu * (1 + np.array(imp.nu_dev))
    np.testing.assert_allclose(d.qfrc_damper[st.THETA_IDX], mu_k * w - nu_k * w ** 3, rtol=1e-12)


def test_joint_damping_is_viscous_on_its_joint():
    c = 0.004
    m = _model(Imperfections(pin_damping=(0.0, 0.0, c), axle_damping=(c, 0.0, 0.0)), torque="none")
    d = mujoco.MjData(m)
    d.qvel[:] = [0.5, 0.7, -0.3, 0.2, 0.1, -0.9]
    mujoco.mj_forward(m, d)
    expect = np.zeros(6)
    expect[st.THETA_IDX[0]] = -c * 0.5
    expect[st.PSI_IDX[2]] = -c * -0.9
    np.testing.assert_allclose(d.qfrc_damper, expect, rtol=1e-12, atol=1e-15)


def test_coulomb_friction_dissipates_f_times_speed():
    # no torque law, Coulomb friction f on the three axles: dE/dt = -f sum |w_k| while every disk
    # slides (MuJoCo's friction is soft: within ~1 % at speeds far above its regularisation)
    f = 2e-3
    m = _model(Imperfections(axle_friction=f), torque="none")
    m.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
    tw = make_twin(torque="none", W=0.3)
    x = tw.initial_state(3)
    q, v = tw.full_state(x)
    d = mujoco.MjData(m)
    d.qpos[:], d.qvel[:] = q, v
    mujoco.mj_forward(m, d)
    e0 = float(d.energy.sum())
    work = 0.0
    slowest = np.inf
    for _ in range(100):
        s0 = np.abs(d.qvel[st.THETA_IDX]).sum()
        mujoco.mj_step(m, d)
        work += 0.5 * (s0 + np.abs(d.qvel[st.THETA_IDX]).sum()) * m.opt.timestep
        slowest = min(slowest, np.abs(d.qvel[st.THETA_IDX]).min())
    mujoco.mj_forward(m, d)
    assert slowest > 0.02  # every disk kept sliding
    assert (e0 - float(d.energy.sum())) == pytest.approx(f * work, rel=0.01)


def test_geometry_beyond_assembly_is_refused_with_the_geometrys_error():
    with pytest.raises(ValueError, match=r"disk 1.*too long to close the linkage"):
        b.TwinParams(imperfections=Imperfections(rod_length_dev=(0.2, 0.0, 0.0)))
    with pytest.raises(ValueError, match=r"disk 3.*too short to close the linkage"):
        make_twin(imperfections={"rod_length_dev": (0.0, 0.0, -0.2)})
    with pytest.raises(ValueError, match=r"rod_mass_dev\[0\] must be > -1"):
        Imperfections(rod_mass_dev=(-1.0, 0.0, 0.0))
    with pytest.raises(TypeError, match="unknown field"):
        b.TwinParams(imperfections={"axle_dz": 0.1})
    with pytest.raises(ValueError, match="three numbers"):
        Imperfections(axle_dx=(0.1, 0.2))


@pytest.mark.parametrize("imp", [
    Imperfections(axle_dx=(0.05, -0.05, 0.0), pin_radius_dev=(0.3, -0.2, 0.0), rod_length_dev=(0.02, 0.0, -0.03)),
    Imperfections(axle_dy=(0.0, 0.02, -0.01), rod_length_dev=(0.0, 0.01, 0.0)),
])
def test_imperfect_lift_closes_mujocos_loops(imp):
    # Mechanism.lift: the engine's own connect constraints and their rates vanish (the ideal lift
    # would miss them by the imperfections' size)
    p = b.TwinParams(imperfections=imp)
    mech = Mechanism(p)
    th = st.project_theta(np.array([0.3, -1.0, 2.0]), p.r, p.R)
    q, v = mech.lift(th, np.array([0.1, 0.2, -0.1]))
    m = b.build_model(p)
    d = mujoco.MjData(m)
    d.qpos[:], d.qvel[:] = q, v
    mujoco.mj_forward(m, d)
    ends = np.array([d.site(n).xpos[:2] for n in b.END_SITES])
    assert np.abs(ends - ends[0]).max() < 1e-12
    assert np.abs(d.efc_J[: d.nefc] @ d.qvel).max() < 1e-8
    qi, _vi = st.lift_arrays(th, v[st.THETA_IDX], p.r, p.R)
    d.qpos[:] = qi
    mujoco.mj_forward(m, d)
    assert np.abs(d.efc_pos[: d.nefc]).max() > 1e-3  # the ideal lift does not close this mechanism


def test_imperfect_closure_reduces_to_the_ideal_one():
    # equal lengths, no offsets: G = rho^2 - R^2 with rho the circumradius, so G / (rho + R) = F
    from linkage import geometry

    mech = Mechanism(b.TwinParams())
    rng = np.random.default_rng(1)
    for _ in range(5):
        th = rng.uniform(-math.pi, math.pi, 3)
        F = float(geometry.closure(th, 0.1, 1.0))
        G = mech.closure(th)
        assert G / (F + 2.0) == pytest.approx(F, abs=1e-12)
    x = np.concatenate([st.project_theta(th, 0.1, 1.0), [0.1, -0.2, 0.05]])
    x[3:] = st.project_omega(x[:3], x[3:], 0.1, 1.0)
    B, Bi = mech.physical_basis(x), st.physical_basis(x, 0.1, 1.0)
    # the same subspace: projector difference
    assert np.abs(B @ B.T - Bi @ Bi.T).max() < 1e-6


def test_make_twin_picks_the_imperfect_system_only_for_geometry():
    assert type(make_twin(imperfections={"axle_friction": 1e-4})).__name__ == "TwinSystem"
    tw = make_twin(imperfections={"axle_dx": (1e-3, 0.0, 0.0)})
    assert isinstance(tw, ImperfectTwinSystem)
    assert tw.params["imperfections"] == {"axle_dx": [1e-3, 0.0, 0.0]}
    with pytest.raises(ValueError, match="full_state"):
        make_twin(imperfections={"axle_dx": 1e-3}, full_state=True)
    x = tw.initial_state(0)
    y = tw.advance(x, 0.0, 0.01, 20)
    assert np.all(np.isfinite(y))


def test_zero_imperfection_twin_runs_as_the_ideal_twin():
    a, z = make_twin(), make_twin(imperfections=Imperfections())
    xa, xz = a.initial_state(2), z.initial_state(2)
    np.testing.assert_array_equal(a.advance(xa, 0.0, 0.01, 50), z.advance(xz, 0.0, 0.01, 50))  # same process


def test_law_peak_torque_and_table_top_units():
    mu, nu = 0.06, 1.5
    w = np.linspace(0, 1, 200001)
    assert law_peak_torque("self", mu, nu) == pytest.approx(float(np.max(mu * w - nu * w ** 3)), rel=1e-9)
    t = TableTop()
    assert t.torque_nm == pytest.approx(t.inertia_si / t.time_s ** 2)
    assert t.mass_kg * t.length_m ** 2 == pytest.approx(t.inertia_si)
    with pytest.raises(ValueError, match="length_m"):
        TableTop(length_m=0.0)
