"""The twin as an analysis.System: construction, advance/trajectory continuity, lifting, observe, errors."""

from __future__ import annotations

import numpy as np
import pytest

from analysis.system import check_system
from linkage import geometry
from linkage.registry import make_system
from linkage.twin import TwinFullSystem, TwinInstabilityError, TwinSystem, make_twin
from linkage.twin import state as st

DT = 1e-3


@pytest.fixture(scope="module")
def twin() -> TwinSystem:
    return make_twin(torque="self", mu=0.06, nu=1.5)


@pytest.fixture(scope="module")
def moving(twin) -> np.ndarray:
    """A state with |theta_dot| ~ 0.3 (the attractor's scale)."""
    x = twin.initial_state(1)
    return twin.advance(twin.project(np.concatenate([x[:3], 30 * x[3:]])), 0.0, DT, 10)


def test_interface_and_registry():
    s = make_system("twin", torque="self", mu=0.06, nu=1.5, r=0.1, R=1.0, rod_mass=0.01)
    check_system(s)
    assert (s.name, s.dim, s.phys_dim, s.autonomous) == ("twin", 6, 4, True)
    assert s.params["mu"] == 0.06 and s.params["r"] == 0.1 and s.default_dt == DT
    f = make_twin(full_state=True)
    check_system(f)
    assert isinstance(f, TwinFullSystem) and f.dim == 12 and f.phys_dim == 4


@pytest.mark.parametrize("kw, exc, word", [
    ({"gamma": 0.05}, TypeError, "gamma"), ({"bogus": 1, "Omega": 2}, TypeError, "Omega, bogus"),
    ({"torque": "none", "mu": 0.1}, TypeError, "mu"), ({"torque": "self", "W": 0.3}, TypeError, "W"),
    ({"r": 1.5}, ValueError, "r"), ({"dt": 0.0}, ValueError, "timestep"),
    ({"full_state": 1}, TypeError, "full_state"), ({"gap_tol": -1.0}, ValueError, "gap_tol"),
    ({"fd_scheme": "backward"}, ValueError, "fd_scheme"), ({"threads": 0}, ValueError, "threads"),
    ({"threads": True}, ValueError, "threads"), ({"fd_eps": 0.1}, ValueError, "fd_eps"),
])
def test_bad_keywords_are_named(kw, exc, word):
    with pytest.raises(exc, match=word):
        make_twin(**kw)


def test_tangent_options():
    """Forward differences by default (central for the 12-D twin), each with its own increment.

    Threads resolved from the default at first use.
    """
    s, c, f = make_twin(), make_twin(fd_scheme="central", fd_eps=3e-5), make_twin(full_state=True)
    assert (s.fd_scheme, s.fd_eps, s.fd_runs) == ("forward", 1e-6, 5)
    assert (c.fd_scheme, c.fd_eps, c.fd_runs) == ("central", 3e-5, 9)
    assert (f.fd_scheme, f.fd_eps) == ("central", 1e-5)
    assert make_twin(threads=3).threads == 3


def test_default_threads(monkeypatch):
    """$LINKAGE_TWIN_THREADS, else 1 inside a Dask worker, else min(2, cores): threads x workers <= cores."""
    import sys
    import types

    from linkage.twin import engine

    monkeypatch.delenv(engine.THREADS_ENV, raising=False)
    monkeypatch.setattr(engine, "_cpu_count", lambda: 16)
    fake = types.ModuleType("distributed")

    def outside():
        raise ValueError("No worker found")
    fake.get_worker = outside
    monkeypatch.setitem(sys.modules, "distributed", fake)
    assert engine.default_threads() == 2
    monkeypatch.setattr(engine, "_cpu_count", lambda: 1)
    assert engine.default_threads() == 1
    fake.get_worker = lambda: object()  # inside a worker
    monkeypatch.setattr(engine, "_cpu_count", lambda: 16)
    assert engine.default_threads() == 1
    assert make_twin().threads == 1
    monkeypatch.setenv(engine.THREADS_ENV, "4")
    assert engine.default_threads() == 4 and make_twin().threads == 4
    assert make_twin(threads=2).threads == 2  # the keyword wins
    monkeypatch.setenv(engine.THREADS_ENV, "many")
    with pytest.raises(ValueError, match=engine.THREADS_ENV):
        engine.default_threads()


def test_none_keywords_are_ignored():
    s = make_twin(torque=None, mu=None, r=None, rod_mass=None)
    assert s.params["torque"] == "self" and s.params["r"] == 0.1


def test_initial_state_is_deterministic_and_closed(twin):
    x, y = twin.initial_state(7), twin.initial_state(7)
    assert np.array_equal(x, y) and not np.array_equal(x, twin.initial_state(8))
    assert abs(geometry.closure(x[:3], 0.1, 1.0)) < 1e-13
    assert np.linalg.norm(x[3:]) == pytest.approx(0.01, rel=1e-9)  # the paper's small initial velocity
    c = make_twin(torque="none", W=0.3).initial_state(0)
    assert 0.5 * c[3:] @ c[3:] == pytest.approx(0.3, rel=1e-9)


def test_continuation_and_trajectory_equal_one_advance(twin, moving):
    a = twin.advance(moving, 0.0, DT, 300)
    b = twin.advance(twin.advance(moving, 0.0, DT, 120), 0.12, DT, 180)
    assert np.array_equal(a, b)  # the engine state is continued, not re-lifted
    X = twin.trajectory(moving, 0.0, DT, 30, 10)
    assert np.array_equal(X[-1], a) and np.array_equal(X[11], twin.advance(moving, 0.0, DT, 120))
    X2 = twin.trajectory(moving, 0.0, DT, 3, 100)  # the stepping path of long sample intervals
    assert np.array_equal(X2[-1], a)
    assert not np.array_equal(moving, twin.advance(moving, 0.0, DT, 1))


def test_dt_is_a_multiple_of_the_timestep(twin, moving):
    assert np.array_equal(twin.advance(moving, 0.0, 3 * DT, 40), twin.advance(moving, 0.0, DT, 120))
    with pytest.raises(ValueError, match="multiple of the twin's timestep"):
        twin.advance(moving, 0.0, 1.5e-3, 2)
    with pytest.raises(ValueError, match=r"make_twin\(dt=0.0005\)"):
        twin.advance(moving, 0.0, 5e-4, 2)


def test_lifting_a_foreign_state_is_consistent(twin, moving):
    """A copy of the state in a fresh system is lifted; it continues within the soft-constraint state."""
    fresh = make_twin(torque="self", mu=0.06, nu=1.5)
    x = twin.advance(moving, 0.0, DT, 200)
    a = twin.advance(x, 0.2, DT, 200)
    b = fresh.advance(x.copy(), 0.2, DT, 200)
    assert 0 < np.abs(a - b).max() < 1e-7


def test_off_surface_and_bad_states_are_refused(twin, moving):
    g = geometry.closure_grad(moving[:3], 0.1, 1.0)
    off = moving.copy()
    off[:3] += 1e-4 * g / (g @ g)  # |F| = 1e-4
    with pytest.raises(ValueError, match=r"off the closure surface.*project"):
        twin.advance(off, 0.0, DT, 1)
    fast = moving.copy()
    fast[3:] += 1e-3 * g / (g @ g)  # dF/dt = 1e-3
    with pytest.raises(ValueError, match="rate_tol"):
        twin.advance(fast, 0.0, DT, 1)
    with pytest.raises(ValueError, match="finite"):
        twin.advance(np.full(6, np.nan), 0.0, DT, 1)
    with pytest.raises(ValueError, match="shape"):
        twin.advance(np.zeros(5), 0.0, DT, 1)
    with pytest.raises(ValueError, match="nsteps"):
        twin.advance(moving, 0.0, DT, 0)
    # a small defect (within input_tol) is projected, not refused
    y = twin.advance(moving + np.array([1e-8, 0, 0, 0, 0, 0]), 0.0, DT, 5)
    assert np.all(np.isfinite(y))
    x0 = moving.copy()
    twin.advance(x0, 0.0, DT, 3)
    assert np.array_equal(x0, moving)  # x is not modified


def test_instability_raises_naming_the_parameters():
    s = make_twin()
    x = s.initial_state(0)
    x = s.project(np.concatenate([x[:3], x[3:] * 1e4]))  # |theta_dot| = 100: far beyond the timestep
    with pytest.raises(TwinInstabilityError, match=r"unstable.*make_twin\(dt="):
        s.advance(x, 0.0, DT, 50)


@pytest.mark.parametrize("threads", [1, 2])
def test_instability_in_the_tangent_map_raises_on_any_thread(threads):
    """A run that goes unstable inside the threaded tangent map raises the same error (no hang)."""
    s = make_twin(threads=threads)
    x = s.initial_state(0)
    x = s.project(np.concatenate([x[:3], x[3:] * 1e4]))
    with pytest.raises(TwinInstabilityError, match=r"unstable"):
        s.advance_tangent(x, 0.0, DT, 100, s.tangent_basis(x))
    y = s.initial_state(1)  # the pool works on afterwards
    assert np.all(np.isfinite(s.advance_tangent(y, 0.0, DT, 100, s.tangent_basis(y))[1]))


def test_closure_failure_raises():
    """Nearly massless rods at high speed: no engine warning, but the loops open; refused by gap_tol."""
    s = make_twin(rod_mass=1e-8)
    x = s.initial_state(0)
    x = s.project(np.concatenate([x[:3], x[3:] * 100]))
    with pytest.raises(TwinInstabilityError, match=r"closure residual .* gap_tol.*rod_mass"):
        s.advance(x, 0.0, DT, 2000)


def test_observe_keys_and_residual(twin, moving):
    X = twin.trajectory(moving, 0.0, DT, 50, 4)
    o = twin.observe(X, DT * 4 * np.arange(1, 51))
    assert set(o) >= {"W", "G", "residual", "F", "cos_theta1", "theta_dot1"}
    assert all(v.shape == (50,) for v in o.values())
    np.testing.assert_allclose(o["W"], 0.5 * np.sum(X[:, 3:] ** 2, axis=1), rtol=1e-15)
    np.testing.assert_allclose(o["G"], np.cos(X[:, :3]).sum(axis=1), rtol=1e-14)
    np.testing.assert_allclose(o["F"], geometry.closure(X[:, :3], 0.1, 1.0), rtol=1e-12, atol=1e-18)
    # the residual is the engine's rod-end gap, not a function of x: compare with the engine states
    q, _v = twin.full_state(X[-1])
    assert o["residual"][-1] == st.closure_gap(q, 0.1, 1.0)
    assert 1e-14 < o["residual"].max() < 1e-7
    # a state the twin did not produce: the gap of rods aimed at the pins' circumcentre
    fresh = make_twin().observe(X[-1])
    assert fresh["residual"][0] == pytest.approx(np.sqrt(3) * abs(o["F"][-1]), rel=0.6)


def test_full_state_system_matches_disk_system(twin, moving):
    f = make_twin(full_state=True)
    y = twin.project(moving)
    z = f.lift(y)
    assert z.shape == (12,) and np.array_equal(z[[0, 1, 2, 6, 7, 8]], y)
    a = f.advance(z, 0.0, DT, 150)
    b = make_twin().advance(y, 0.0, DT, 150)  # fresh: lifted the same way
    np.testing.assert_array_equal(a[[0, 1, 2, 6, 7, 8]], b)
    Z = f.trajectory(z, 0.0, DT, 15, 10)
    assert np.array_equal(Z[-1], a)
    o = f.observe(Z)
    assert o["residual"].max() < 1e-7 and set(o) >= {"W", "G", "F", "residual"}
    q, v = f.to_engine(a)
    assert np.array_equal(f.from_engine(q, v), a)
