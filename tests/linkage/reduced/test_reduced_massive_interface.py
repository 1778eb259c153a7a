"""The massive-rod linkage through the reduced systems' interface contract (the generic tests, W read as its total kinetic energy).

The generic tests of ``test_reduced_interface.py`` and ``test_reduced_tangent.py`` that hold for
every reduced system are imported here and run on the ``system`` fixture of this module (massive
cases), which overrides the conftest's. The three that assume W = |theta_dot|^2 / 2, the Schwarz
constraint G or the uniform rotation as a solution have their massive form below: W is the total
kinetic energy w^T M(theta) w / 2 (rods included), the constraint is the closure F(theta; r, R).
"""

from __future__ import annotations

import numpy as np
import pytest
from reduced_helpers import lively_state, wrap
from test_reduced_interface import (  # noqa: F401  (collected here: the contract, run on massive)
    test_advance_does_not_modify_its_input_and_trajectory_equals_repeated_advance,
    test_every_system_implements_the_interface,
    test_non_finite_input_and_bad_shapes_raise,
    test_sample_orbit_uses_the_fast_path,
)
from test_reduced_tangent import (  # noqa: F401
    test_jacobian_and_divergence_against_finite_differences,
    test_projected_tangent_vectors_stay_in_the_physical_tangent_space,
    test_tangent_map_is_the_derivative_of_the_flow,
)

from linkage import geometry
from linkage.reduced import make_reduced

#: (keywords) of the massive cases: the twin's rods with law (18), heavy rods with law (15) on a
#: bigger pin, and the conservative flow with heavy rods and a lighter disk.
CASES = [
    {"torque": "self"},
    {"torque": "energy", "rod_mass": 0.2, "r": 0.2, "rod_radius": 0.03},
    {"torque": "none", "W": 0.3, "rod_mass": 0.1, "r": 0.15, "disk_inertia": 0.8},
]
IDS = ["self", "energy-heavy", "none-heavy"]


@pytest.fixture(params=CASES, ids=IDS)
def system(request):
    """The massive-rod linkage at each case in turn (overrides the conftest's fixture here)."""
    return make_reduced("massive", **request.param)


def _kinetic(s, x) -> float:
    """w^T M(theta) w / 2 from the mass matrix of ``dynamics`` (independent of the observable's kernel)."""
    M = s.dynamics(x)["M"]
    return float(0.5 * x[3:6] @ M @ x[3:6])


def test_initial_state_is_deterministic_on_the_closure_and_at_the_documented_energy(system):
    a, b, c = system.initial_state(5), system.initial_state(5), system.initial_state(6)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)
    np.testing.assert_array_equal(system.initial_state(None), system.initial_state(0))
    P = system.params
    assert abs(geometry.closure(a[:3], P["r"], P["R"])) < 1e-12
    assert system.residual(a) < 1e-12
    if P["torque"] == "none":
        assert system.observe(a)["W"][0] == pytest.approx(P["W"], rel=1e-12)   # total energy, rods in
    else:
        assert np.linalg.norm(a[3:6]) == pytest.approx(0.01, rel=1e-9)       # the paper's small speed


def test_observe_reads_W_as_the_total_kinetic_energy_and_its_disk_share(system):
    X = np.stack([lively_state(system, seed=k) for k in range(3)])
    o = system.observe(X, np.zeros(3))
    assert {"W", "W_disks", "W_rods", "G", "F", "residual", "Lambda", "cos_theta1", "theta_dot1"} <= set(o)
    assert all(v.shape == (3,) for v in o.values())
    np.testing.assert_allclose(o["W"], [_kinetic(system, x) for x in X], rtol=1e-13)
    inertia = system.params["disk_inertia"]
    np.testing.assert_allclose(o["W_disks"], 0.5 * inertia * (X[:, 3:6] ** 2).sum(axis=1), rtol=1e-14)
    np.testing.assert_allclose(o["W_rods"], o["W"] - o["W_disks"], rtol=0, atol=1e-16)
    assert np.all(o["W_rods"] > 0)                               # massive rods carry energy
    np.testing.assert_allclose(o["G"], np.cos(X[:, :3]).sum(axis=1))
    P = system.params
    np.testing.assert_allclose(o["F"], [geometry.closure(x[:3], P["r"], P["R"]) for x in X], atol=1e-15)
    assert system.observe(X[0])["W"].shape == (1,)


def test_tangent_basis_spans_the_linearised_closure(system):
    x = lively_state(system)
    B = system.tangent_basis(x)
    assert B.shape == (6, 4)
    np.testing.assert_allclose(B.T @ B, np.eye(4), atol=1e-13)
    P = system.params
    r, R = P["r"], P["R"]

    def f_and_fdot(y):
        return np.array([geometry.closure(y[:3], r, R), geometry.closure_grad(y[:3], r, R) @ y[3:6]])

    h = 1e-6
    for j in range(4):
        d = (f_and_fdot(x + h * B[:, j]) - f_and_fdot(x - h * B[:, j])) / (2 * h)
        assert np.max(np.abs(d)) < 1e-8


def test_unprojected_tangent_map_is_the_derivative_of_the_unprojected_flow():
    s = make_reduced("massive", torque="self", rod_mass=0.2, r=0.2, project=False, drift_tol=1.0)
    x = lively_state(make_reduced("massive", torque="self", rod_mass=0.2, r=0.2))
    _x1, V = s.advance_tangent(x, 0.0, 0.02, 40, np.eye(6))
    h = 1e-6
    Vfd = np.column_stack([wrap(s.advance(x + h * e, 0.0, 0.02, 40) - s.advance(x - h * e, 0.0, 0.02, 40))
                           / (2 * h) for e in np.eye(6)])
    assert np.max(np.abs(V - Vfd)) < 1e-7 * max(1.0, np.max(np.abs(V)))
    assert np.linalg.matrix_rank(V, tol=1e-6) == 6               # the normal directions survive
