"""Ginelli covariant Lyapunov vectors: eigenvectors of linear maps, covariance, and the forward/adjoint angle."""

import itertools
import math

import numpy as np
import pytest
import testsystems as ts

from analysis import covariant_lyapunov_vectors, hyperbolicity_angles, lyapunov_spectrum
from analysis.clv import split_angles, subspace_angle, vector_angle


def test_linear_map_clvs_are_its_eigenvectors():
    rng = np.random.default_rng(3)
    S = np.eye(4) + 0.6 * rng.standard_normal((4, 4))
    eigs = np.array([2.5, 1.3, -0.8, 0.3])
    A = S @ np.diag(eigs) @ np.linalg.inv(S)
    r = covariant_lyapunov_vectors(ts.linear_map(A), dt=1.0, T=20, every=1, forward_transient=60,
                                   backward_transient=60, store_vectors=True)
    np.testing.assert_allclose(r.exponents, np.log(np.abs(eigs)), atol=0.1)  # 20 steps of QR
    E = S / np.linalg.norm(S, axis=0)
    for c, (i, j) in enumerate(r.pairs):
        np.testing.assert_allclose(r.pair_angles[:, c], vector_angle(E[:, i], E[:, j]), atol=1e-9)
    for j in range(1, 4):
        np.testing.assert_allclose(r.split_angles[:, j - 1], subspace_angle(E[:, :j], E[:, j:]), atol=1e-9)
    for k in range(4):
        cosines = np.abs(r.vectors[:, :, k] @ E[:, k])
        np.testing.assert_allclose(cosines, 1.0, atol=1e-12)


def test_clvs_are_covariant_along_a_chaotic_orbit():
    s = ts.lorenz()
    r = covariant_lyapunov_vectors(s, dt=0.01, T=3.0, every=10, transient=10.0, forward_transient=20.0,
                                   backward_transient=20.0, physical=False, store_vectors=True)
    x = s.initial_state(0)
    x = s.advance(x, 0.0, 0.01, 1000 + 2000)  # transient + forward transient: the first CLV time
    for k in range(len(r.t) - 1):
        x1, V1 = s.advance_tangent(x, r.t[k], 0.01, 10, r.vectors[k])
        for j in range(3):
            assert vector_angle(V1[:, j], r.vectors[k + 1][:, j]) < 1e-8
        x = x1


def test_leading_split_angle_equals_the_forward_adjoint_angle():
    s = ts.lorenz()
    kw = dict(dt=0.01, T=100.0, every=10, transient=10.0, forward_transient=30.0,
              backward_transient=30.0, physical=False, seed=3)
    a = hyperbolicity_angles(s, **kw)
    c = covariant_lyapunov_vectors(s, **kw)
    np.testing.assert_allclose(c.split_angles[:, 0], a.phi, atol=1e-8)
    assert a.stats["phi_min"] < 0.1  # Lorenz: the unstable and neutral directions nearly touch
    lya = lyapunov_spectrum(s, dt=0.01, T=100.0, transient=40.0, physical=False)
    np.testing.assert_allclose(c.exponents, lya.exponents, atol=0.1)


def test_physical_clvs_of_the_constrained_system_match_the_angle_method():
    s = ts.ConstrainedLorenz(c=5.0)
    kw = dict(dt=0.01, T=30.0, every=10, transient=10.0, forward_transient=20.0,
              backward_transient=20.0, physical=True, seed=1)
    a = hyperbolicity_angles(s, **kw)
    c = covariant_lyapunov_vectors(s, **kw)
    assert c.physical and c.split_angles.shape == (len(a.phi), 2)
    np.testing.assert_allclose(c.split_angles[:, 0], a.phi, atol=1e-8)
    assert c.exponents[0] == pytest.approx(0.9, abs=0.3)


def test_split_angles_agree_with_principal_angles():
    rng = np.random.default_rng(0)
    for q, m in ((3, 3), (5, 5), (6, 4)):
        G = rng.standard_normal((q, m))
        ref = [subspace_angle(G[:, :j], G[:, j:]) for j in range(1, m)]
        np.testing.assert_allclose(split_angles(G), ref, atol=1e-12)
    # near-tangent planes: the small angle is resolved
    a = 1e-7
    G = np.array([[1, 0, math.cos(a)], [0, 1, 0], [0, 0, math.sin(a)]], float)
    assert split_angles(G)[1] == pytest.approx(a, rel=1e-6)
    assert vector_angle(G[:, 0], G[:, 2]) == pytest.approx(a, rel=1e-6)


def test_pairs_and_statistics_are_complete():
    A = np.diag([2.0, 1.0, 0.5])
    r = covariant_lyapunov_vectors(ts.linear_map(A), dt=1.0, T=10, every=1, forward_transient=30,
                                   backward_transient=30)
    assert r.pairs == list(itertools.combinations(range(3), 2))
    st = r.pair_statistics()
    assert set(st) == set(r.pairs)
    assert all(v["phi_min"] == pytest.approx(math.pi / 2) for v in st.values())
    assert len(r.split_statistics()) == 2
    with pytest.raises(ValueError, match="k"):
        covariant_lyapunov_vectors(ts.linear_map(A), dt=1.0, T=10, k=1)
