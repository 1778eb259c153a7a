"""Angle criterion: forward unstable vector and backward adjoint vector, checkpointed, physical or full space."""

import math

import numpy as np
import pytest
import testsystems as ts

from analysis import angle_histogram, angle_statistics, hyperbolicity_angles
from analysis.angles import default_checkpoint
from analysis.tangent import TangentMap


def skewed_map(angles_to_first, eigs):
    """A linear map whose eigenvector k (k >= 1) makes angle angles_to_first[k-1] with eigenvector 0 (in a plane)."""
    n = len(eigs)
    S = np.zeros((n, n))
    S[0, 0] = 1.0
    for k, a in enumerate(angles_to_first, start=1):
        S[0, k] = math.cos(a)
        S[k, k] = math.sin(a)
    return S @ np.diag(eigs) @ np.linalg.inv(S), S


@pytest.mark.parametrize("alpha", [0.05, 0.3, 1.2])
def test_linear_map_angle_is_the_angle_between_its_eigenvectors(alpha):
    A, _ = skewed_map([alpha], [2.0, 0.5])
    r = hyperbolicity_angles(ts.linear_map(A), dt=1.0, T=60, every=1, forward_transient=40,
                             backward_transient=40)
    np.testing.assert_allclose(r.phi, alpha, atol=1e-12)
    assert r.lambda1_forward == pytest.approx(math.log(2.0), abs=1e-12)
    assert r.lambda1_adjoint == pytest.approx(math.log(2.0), abs=1e-12)


def test_alignment_efolds_tell_when_the_end_angles_are_converged():
    """With a neutral second direction (as for a flow) the vectors converge at rate lambda1 itself."""
    from analysis.angles import ALIGN_EFOLDS_MIN

    A, _ = skewed_map([0.3], [2.0, 1.0])  # lambda1 = ln 2, lambda2 = 0
    short = hyperbolicity_angles(ts.linear_map(A), dt=1.0, T=20, every=1, forward_transient=1,
                                 backward_transient=2, seed=3)
    long = hyperbolicity_angles(ts.linear_map(A), dt=1.0, T=20, every=1, forward_transient=30,
                                backward_transient=30, seed=3)
    assert short.alignment_efolds == pytest.approx(short.lambda1_forward * 1.0, rel=1e-12)  # the shorter end
    assert short.summary()["alignment_efolds"] == short.alignment_efolds
    assert short.alignment_efolds < ALIGN_EFOLDS_MIN < long.alignment_efolds
    assert np.max(np.abs(short.phi - 0.3)) > 1e-3     # the end angles are off
    np.testing.assert_allclose(long.phi, 0.3, atol=1e-7)


def test_three_dimensional_map_angle_to_the_stable_plus_neutral_plane():
    A, S = skewed_map([0.7, 1.1], [1.8, 1.0, 0.4])
    e = S / np.linalg.norm(S, axis=0)
    normal = np.cross(e[:, 1], e[:, 2])
    expected = math.asin(abs(e[:, 0] @ normal) / np.linalg.norm(normal))
    r = hyperbolicity_angles(ts.linear_map(A), dt=1.0, T=50, every=2, forward_transient=60,
                             backward_transient=60)
    np.testing.assert_allclose(r.phi, expected, atol=1e-10)
    assert r.physical  # p = n: the physical space is all of R^n


def test_hyperbolic_map_stays_away_from_zero_and_henon_map_reaches_it():
    cat = hyperbolicity_angles(ts.cat_map(0.1), dt=1.0, T=5000, every=1, transient=100)
    henon = hyperbolicity_angles(ts.henon_map(), dt=1.0, T=5000, every=1, transient=100)
    assert cat.stats["phi_min"] > 1.4          # Anosov: E^u and E^s nearly orthogonal
    assert henon.stats["phi_min"] < 0.01       # homoclinic tangencies
    assert henon.stats["phi_q01"] < 0.2
    # both vectors grow at the leading exponent (Henon: 0.4192)
    assert henon.lambda1_forward == pytest.approx(0.4192, abs=0.03)  # 5000 iterations: +- 0.01
    assert henon.lambda1_adjoint == pytest.approx(henon.lambda1_forward, abs=1e-3)


def test_checkpointing_gives_the_same_angles_as_storing_everything():
    s = ts.ConstrainedLorenz(c=5.0)
    kw = dict(dt=0.01, T=20.0, every=5, transient=5.0, forward_transient=10.0,
              backward_transient=10.0, seed=2)
    store_all = hyperbolicity_angles(s, checkpoint=10**9, **kw)
    K = store_all.checkpoint
    assert store_all.n_checkpoints == 1
    for C in (1, 7, None):
        r = hyperbolicity_angles(s, checkpoint=C, **kw)
        np.testing.assert_allclose(r.phi, store_all.phi, rtol=0, atol=1e-11)
        np.testing.assert_array_equal(r.t, store_all.t)
    auto = hyperbolicity_angles(s, **kw)
    assert auto.checkpoint == default_checkpoint(K, 4, 3)
    assert auto.memory_floats < store_all.memory_floats / 4


def reference_angles(system, x0, dt, every, Kf, Km, Kb, seed, physical):
    """Slow reference: store every restricted matrix A_k, power iterations forward and backward."""
    tm = TangentMap(system, physical=physical)
    rng = np.random.default_rng(seed)
    x, t = x0.copy(), 0.0
    B = tm.basis(x)
    As = []
    for k in range(Kf + Km + Kb):
        x1, V1 = system.advance_tangent(x, t + k * dt * every, dt, every,
                                        np.eye(system.dim) if B is None else B)
        B1 = tm.basis(x1)
        As.append(V1 if B1 is None else B1.T @ V1)
        x, B = x1, B1
    v = rng.standard_normal(tm.q)
    vs = []
    for A in As:
        vs.append(v / np.linalg.norm(v))
        v = A @ vs[-1]
    u = rng.standard_normal(tm.q)
    phi = np.empty(Km)
    for k in range(len(As) - 1, Kf - 1, -1):
        u = As[k].T @ u
        u /= np.linalg.norm(u)
        if k < Kf + Km:
            phi[k - Kf] = math.asin(min(1.0, abs(vs[k] @ u)))
    return phi


@pytest.mark.parametrize("physical", [True, False])
def test_fast_path_matches_a_store_everything_reference(physical):
    s = ts.ConstrainedLorenz(c=0.5)
    x0 = s.initial_state(0)
    r = hyperbolicity_angles(s, x0, dt=0.01, T=10.0, every=10, forward_transient=10.0,
                             backward_transient=10.0, physical=physical, seed=5)
    ref = reference_angles(s, x0, 0.01, 10, 100, 100, 100, 5, physical)
    np.testing.assert_allclose(r.phi, ref, atol=1e-9)
    assert r.physical is physical


def test_physical_space_follows_the_physical_unstable_direction():
    s = ts.ConstrainedLorenz(c=5.0)
    kw = dict(dt=0.01, T=50.0, every=10, transient=10.0)
    phys = hyperbolicity_angles(s, physical=True, **kw)
    full = hyperbolicity_angles(s, physical=False, **kw)
    assert phys.lambda1_forward == pytest.approx(0.9, abs=0.25)  # Lorenz's
    assert full.lambda1_forward == pytest.approx(5.0, abs=1e-3)  # the transverse direction


def test_statistics_and_histogram():
    phi = np.linspace(0.0, 1.0, 1001)
    st = angle_statistics(phi)
    assert st["phi_min"] == 0.0 and st["n"] == 1001
    assert st["phi_q001"] == pytest.approx(0.001)
    assert st["phi_q01"] == pytest.approx(0.01)
    assert st["phi_median"] == pytest.approx(0.5)
    assert st["phi_mean"] == pytest.approx(0.5)
    dens, edges = angle_histogram(phi, bins=50)
    assert edges[0] == 0 and edges[-1] == pytest.approx(math.pi / 2)
    assert np.sum(dens * np.diff(edges)) == pytest.approx(1.0)
    _d, e_deg = angle_histogram(phi, bins=9, degrees=True)
    assert e_deg[-1] == pytest.approx(90.0)
    with pytest.raises(ValueError, match="empty"):
        angle_statistics([])


def test_bad_input_is_a_clear_error():
    s = ts.lorenz()
    with pytest.raises(ValueError, match="T"):
        hyperbolicity_angles(s, dt=0.01, T=0.0)
    with pytest.raises(ValueError, match="forward_transient"):
        hyperbolicity_angles(s, dt=0.01, T=1.0, forward_transient=-1.0)
    with pytest.raises(ValueError, match="checkpoint"):
        hyperbolicity_angles(s, dt=0.01, T=1.0, checkpoint=0)
    with pytest.raises(ValueError, match="every"):
        hyperbolicity_angles(s, dt=0.01, T=1.0, every=0)
