"""The reduced systems implement analysis.System: parameters, defaults, input checks, observables."""

from __future__ import annotations

import math

import numpy as np
import pytest
from reduced_helpers import lively_state

from analysis.orbit import sample_orbit
from analysis.system import System, check_system
from linkage.reduced import circuit_parameters, make_reduced
from linkage.registry import make_system


def test_every_system_implements_the_interface(system):
    check_system(system)
    assert isinstance(system, System)
    assert system.dim == (7 if system.name.startswith("circuit") else 6)
    assert system.phys_dim == (4 if system.constrained else system.dim)
    assert system.autonomous == (system.name != "circuit")
    assert system.default_dt > 0
    import json

    json.dumps(system.params)


def test_registry_builds_reduced_systems():
    s = make_system("hinge", torque="energy", mu=0.2)
    assert s.params == {"torque": "energy", "mu": 0.2, "nu": 1.5}


def test_defaults_are_the_papers():
    assert make_reduced("geodesic").params == {"W": 0.3}
    assert make_reduced("hinge").params == {"torque": "self", "mu": 0.06, "nu": 1.5}
    assert make_reduced("hinge", torque="energy").params == {"torque": "energy", "mu": 0.12, "nu": 1.5}
    assert make_reduced("potential").params == {"torque": "self", "mu": 0.06, "nu": 1.5}
    assert make_reduced("exact").params == {"torque": "self", "mu": 0.06, "nu": 1.5, "r": 0.1, "R": 1.0}
    c = make_reduced("circuit").params
    nominal = circuit_parameters()
    for k in ("mu", "nu", "gamma", "Omega"):
        assert c[k] == pytest.approx(nominal[k], rel=1e-4)
    assert set(make_reduced("circuit-averaged").params) == {"mu", "nu", "gamma"}


@pytest.mark.parametrize("name, kw, bad", [
    ("geodesic", {"mu": 0.1}, "mu"),
    ("hinge", {"r": 0.1}, "r"),
    ("hinge", {"gamma": 0.1}, "gamma"),
    ("hinge", {"rod_mass": 0.1}, "rod_mass"),
    ("hinge", {"torque": "self", "W": 0.2}, "W"),
    ("hinge", {"torque": "none", "mu": 0.2}, "mu"),
    ("potential", {"Omega": 3.0}, "Omega"),
    ("circuit", {"torque": "self"}, "torque"),
    ("circuit-averaged", {"Omega": 20.0}, "Omega"),
    ("exact", {"bogus": 1.0}, "bogus"),
])
def test_parameters_that_do_not_apply_are_refused_by_name(name, kw, bad):
    with pytest.raises(TypeError, match=bad):
        make_reduced(name, **kw)


@pytest.mark.parametrize("name, kw, match", [
    ("hinge", {"torque": "magic"}, "torque"),
    ("geodesic", {"torque": "self"}, "hinge"),
    ("geodesic", {"W": -1.0}, "W"),
    ("hinge", {"mu": math.nan}, "mu"),
    ("hinge", {"nu": -1.0}, "nu"),
    ("exact", {"r": 1.5}, "r"),
    ("exact", {"R": 0.0}, "R"),
    ("circuit", {"Omega": 0.0}, "Omega"),
    ("circuit", {"gamma": -0.1}, "gamma"),
    ("nonsense", {}, "nonsense"),
])
def test_bad_values_are_refused_with_the_parameter_named(name, kw, match):
    with pytest.raises(ValueError, match=match):
        make_reduced(name, **kw)


def test_initial_state_is_deterministic_and_on_the_constraint(system):
    a = system.initial_state(5)
    b = system.initial_state(5)
    c = system.initial_state(6)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)
    np.testing.assert_array_equal(system.initial_state(None), system.initial_state(0))
    assert abs(np.cos(a[:3]).sum()) < 1e-12 or system.name == "exact"
    if system.constrained:
        assert system.residual(a) < 1e-12
    W = system.observe(a)["W"][0]
    if system.name == "geodesic":
        assert W == pytest.approx(0.3, rel=1e-12)
    else:
        assert W == pytest.approx(5e-5, rel=1e-9)  # the paper's "small initial velocity"


def test_non_finite_input_and_bad_shapes_raise(system):
    x = system.initial_state(0)
    bad = x.copy()
    bad[4] = np.nan
    with pytest.raises(ValueError, match="finite"):
        system.advance(bad, 0.0, 0.01, 1)
    with pytest.raises(ValueError, match="shape"):
        system.advance(x[:5], 0.0, 0.01, 1)
    with pytest.raises(ValueError, match="dt"):
        system.advance(x, 0.0, -0.01, 1)
    with pytest.raises(ValueError, match="nsteps"):
        system.advance(x, 0.0, 0.01, 0)
    with pytest.raises(ValueError, match="V"):
        system.advance_tangent(x, 0.0, 0.01, 1, np.eye(system.dim)[:3])
    with pytest.raises(ValueError, match="finite"):
        system.observe(bad[None, :])


def test_blow_up_is_reported_not_returned():
    s = make_reduced("potential", mu=50.0, nu=0.0)  # no saturation: the rotors spin up without bound
    x = s.initial_state(0)
    x[3:6] = 1e3
    with pytest.raises(ValueError, match="non-finite"):
        s.advance(x, 0.0, 0.5, 10_000)


def test_advance_does_not_modify_its_input_and_trajectory_equals_repeated_advance(system):
    x = lively_state(system)
    x_copy = x.copy()
    t0 = 0.37
    dt = system.default_dt
    X = system.trajectory(x, t0, dt, 4, 25)
    np.testing.assert_array_equal(x, x_copy)
    y, t = x, t0
    for k in range(4):
        y = system.advance(y, t, dt, 25)
        t = t0 + 25 * (k + 1) * dt
        np.testing.assert_allclose(y, X[k], rtol=0, atol=1e-13)


def test_sample_orbit_uses_the_fast_path(system):
    orb = sample_orbit(system, dt=system.default_dt, T=2.0, every=5, transient=1.0, seed=1)
    assert orb.complete and orb.X.shape == (len(orb.t), system.dim)
    np.testing.assert_allclose(np.diff(orb.t), 5 * system.default_dt)


def test_observe_keys(system):
    X = np.stack([system.initial_state(k) for k in range(3)])
    o = system.observe(X, np.zeros(3))
    keys = {"W", "G", "cos_theta1", "theta_dot1"}
    if system.constrained:
        keys |= {"residual", "Lambda"}
    if system.name.startswith("circuit"):
        keys |= {"u1", "w"}
    assert keys <= set(o)
    for v in o.values():
        assert v.shape == (3,)
    np.testing.assert_allclose(o["W"], 0.5 * (X[:, 3:6] ** 2).sum(axis=1))
    np.testing.assert_allclose(o["G"], np.cos(X[:, :3]).sum(axis=1))
    assert system.observe(X[0])["W"].shape == (1,)


def test_tangent_basis_spans_the_linearised_constraint(system):
    x = lively_state(system)
    B = system.tangent_basis(x)
    assert B.shape == (system.dim, system.phys_dim)
    np.testing.assert_allclose(B.T @ B, np.eye(system.phys_dim), atol=1e-13)
    if system.constrained:
        # the perturbations keep C and C_dot zero to first order: check by finite differences
        h = 1e-6
        for j in range(B.shape[1]):
            rp = _c_and_cdot(system, x + h * B[:, j])
            rm = _c_and_cdot(system, x - h * B[:, j])
            assert np.max(np.abs(rp - rm)) / (2 * h) < 1e-8


def _c_and_cdot(system, x):
    from linkage.geometry import closure, closure_grad

    if system.name == "exact":
        r, R = system.params["r"], system.params["R"]
        return np.array([closure(x[:3], r, R), closure_grad(x[:3], r, R) @ x[3:6]])
    return np.array([np.cos(x[:3]).sum(), -np.sin(x[:3]) @ x[3:6]])


def test_angles_stay_small_over_long_runs():
    s = make_reduced("hinge", torque="energy", mu=0.5)
    X = s.trajectory(s.initial_state(0), 0.0, 0.02, 50, 2000)
    assert np.all(np.abs(X[:, :3]) <= 4 * np.pi + 1e-12)
    assert np.max(np.abs(s.observe(X)["residual"])) < 1e-12


def test_stale_numba_cache_entries_are_dropped_when_a_dependency_changes(tmp_path):
    """Numba checks a cached kernel only against its own file; the package checks its sources."""
    from linkage.reduced.cache import _STAMP, fingerprint, invalidate_stale

    for name in ("kernels.hinge_trajectory-1.py311.nbi", "exact.exact_field-2.py311.1.nbc",
                 "other.f-3.py311.nbi"):
        (tmp_path / name).write_text("x")
    (tmp_path / _STAMP).write_text("an old fingerprint\n")
    assert invalidate_stale(tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == [_STAMP, "other.f-3.py311.nbi"]
    assert (tmp_path / _STAMP).read_text().strip() == fingerprint()
    (tmp_path / "kernels.x-1.py311.nbi").write_text("x")
    assert not invalidate_stale(tmp_path)  # sources unchanged: kept
    assert (tmp_path / "kernels.x-1.py311.nbi").exists()
