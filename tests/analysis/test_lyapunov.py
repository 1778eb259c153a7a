"""Benettin spectra on systems with known exponents: linear flows and maps, Lorenz, Rossler, Henon-Heiles."""

import math

import numpy as np
import pytest
import testsystems as ts

import analysis
from analysis import LyapunovStepper, lyapunov_spectrum

LORENZ_L1 = 0.9056  # published (Sprott; Viswanath 0.9056)


def test_linear_flow_exponents_are_the_real_parts_of_the_eigenvalues():
    A = np.array([[0.3, -2.0, 1.0], [2.0, 0.3, 0.5], [0.0, 0.0, -1.0]])  # 0.3 +- 2i, -1 (non-normal)
    r = lyapunov_spectrum(ts.linear_flow(A), dt=0.01, T=100.0, physical=False, tangent_transient=10)
    np.testing.assert_allclose(r.exponents, [0.3, 0.3, -1.0], atol=0.02)


def test_linear_map_exponents_are_log_moduli_of_the_eigenvalues_full_and_partial():
    S = np.array([[1.0, 0.4, 0.1], [0.0, 1.0, -0.3], [0.2, 0.0, 1.0]])
    A = S @ np.diag([2.0, -1.5, 0.5]) @ np.linalg.inv(S)
    s = ts.linear_map(A)
    full = lyapunov_spectrum(s, dt=1.0, T=400, ortho_every=4, physical=False, tangent_transient=40)
    np.testing.assert_allclose(full.exponents, np.log([2.0, 1.5, 0.5]), atol=2e-3)
    part = lyapunov_spectrum(s, dt=1.0, T=400, ortho_every=4, k=2, physical=False, tangent_transient=40)
    assert part.exponents.shape == (2,)
    np.testing.assert_allclose(part.exponents, full.exponents[:2], atol=2e-3)


def test_lorenz_spectrum_published_leading_exponent_zero_exponent_and_divergence():
    s = ts.lorenz()
    r = lyapunov_spectrum(s, dt=0.01, T=2000.0, transient=20.0, physical=False, nseg=10)
    l1, l2, l3 = r.exponents
    assert 0 < r.stderr[0] < 0.02
    assert abs(l1 - LORENZ_L1) < 4 * r.stderr[0] + 0.005
    assert abs(l2) < 4 * r.stderr[1] + 0.005  # autonomous flow: one zero exponent
    assert l3 < -14
    beta = 8.0 / 3.0
    assert r.mean_divergence == pytest.approx(-(10 + 1 + beta), abs=1e-9)
    # the exponents are those of the RK4 map: the stiff one is off by ~ |l3| (|l3| dt)^4 / 120
    rk4 = abs(l3) * (abs(l3) * 0.01) ** 4 / 120
    assert r.exponents.sum() == pytest.approx(r.mean_divergence, abs=3 * rk4)


def test_rossler_sum_of_exponents_equals_mean_divergence_along_the_orbit():
    s = ts.rossler()
    r = lyapunov_spectrum(s, dt=0.01, T=500.0, transient=50.0, physical=False)
    # the divergence a + x - c varies along the orbit: the check is not a constant identity
    xs = analysis.sample_orbit(s, r.x_final, dt=0.01, T=50, every=10).X
    assert np.std([s.divergence(x, 0.0) for x in xs]) > 0.5
    assert r.exponents.sum() == pytest.approx(r.mean_divergence, abs=1e-4)
    assert abs(r.exponents[1]) < 4 * r.stderr[1] + 0.005
    assert r.exponents[0] > 0.03


def test_hamiltonian_exponents_come_in_plus_minus_pairs():
    s = ts.henon_heiles(0.15)
    r = lyapunov_spectrum(s, dt=0.02, T=2000.0, physical=False)
    l1, l2, l3, l4 = r.exponents
    assert l1 > 0.05  # a chaotic orbit
    assert l1 + l4 == pytest.approx(0.0, abs=1e-3)
    assert l2 + l3 == pytest.approx(0.0, abs=1e-3)
    assert abs(l2) < 0.01
    assert ts.hh_energy(r.x_final)[0] == pytest.approx(0.15, abs=1e-5)


def test_physical_restriction_removes_a_transversally_unstable_direction():
    s = ts.ConstrainedLorenz(c=5.0)
    phys = lyapunov_spectrum(s, dt=0.01, T=300.0, transient=10.0, physical=True)
    full = lyapunov_spectrum(s, dt=0.01, T=300.0, transient=10.0, physical=False)
    assert phys.physical and not full.physical
    assert phys.exponents.shape == (3,) and full.exponents.shape == (4,)
    assert full.exponents[0] == pytest.approx(5.0, abs=1e-3)  # the non-physical direction
    assert abs(phys.exponents[0] - LORENZ_L1) < 4 * phys.stderr[0] + 0.01
    err = 4 * np.hypot(phys.stderr, full.stderr[1:]) + 0.01
    assert np.all(np.abs(phys.exponents - full.exponents[1:]) < err)
    assert phys.exponents[-1] < -14


def test_same_seed_same_numbers_and_other_seeds_scatter_as_the_error_bars_say():
    s = ts.lorenz()
    kw = dict(dt=0.01, T=200.0, transient=10.0, physical=False, nseg=8)
    a = lyapunov_spectrum(s, seed=1, **kw)
    b = lyapunov_spectrum(s, seed=1, **kw)
    np.testing.assert_array_equal(a.exponents, b.exponents)
    np.testing.assert_array_equal(a.stderr, b.stderr)
    runs = [lyapunov_spectrum(s, seed=sd, **kw) for sd in range(2, 8)]
    l1 = np.array([r.exponents[0] for r in runs])
    assert len(set(l1)) == len(l1)
    spread = l1.std(ddof=1)
    typical = np.mean([r.stderr[0] for r in runs])
    assert 0.3 < spread / typical < 3.0


def test_result_does_not_depend_on_the_reorthonormalisation_interval():
    # QR of the products gives the same R diagonal whatever the interval (exact arithmetic)
    s = ts.lorenz()
    a = lyapunov_spectrum(s, dt=0.01, T=200.0, ortho_every=5, tangent_transient=10.0, physical=False)
    b = lyapunov_spectrum(s, dt=0.01, T=200.0, ortho_every=20, tangent_transient=10.0, physical=False)
    np.testing.assert_allclose(a.exponents, b.exponents, rtol=0, atol=1e-8)
    np.testing.assert_allclose(a.segments, b.segments, rtol=0, atol=1e-8)


def test_running_estimates_end_at_the_result_and_error_bars_from_segments():
    s = ts.lorenz()
    r = lyapunov_spectrum(s, dt=0.01, T=100.0, nseg=5, record_every=10, physical=False)
    assert r.running.shape == (len(r.running_t), 3)
    assert np.all(np.diff(r.running_t) > 0)
    assert r.running_t[-1] == pytest.approx(r.T)
    np.testing.assert_allclose(r.running[-1], r.exponents, atol=1e-12)
    np.testing.assert_allclose(r.exponents, r.segments.mean(axis=0), atol=1e-12)
    np.testing.assert_allclose(r.stderr, r.segments.std(axis=0, ddof=1) / math.sqrt(5))


def test_nonautonomous_flow_sees_the_true_time():
    # x' = (a + b cos(W t)) x has exponent a; a stepper that restarted t each interval would not
    s = ts.scalar_periodic(a=-0.3, b=2.0, W=1.3)
    r = lyapunov_spectrum(s, dt=0.01, T=200.0, ortho_every=10, physical=False, tangent_transient=0)
    assert r.exponents[0] == pytest.approx(-0.3, abs=0.02)


def test_one_tangent_call_per_interval_and_stepper_loop_equals_one_call():
    s = ts.lorenz()
    s.calls = 0
    r = lyapunov_spectrum(s, dt=0.01, T=50.0, transient=1.0, tangent_transient=5.0, ortho_every=10,
                          physical=False, seed=4)
    # 1 transient call (advance) + 50 alignment intervals + 500 averaged intervals
    assert s.calls == 1 + 50 + 500
    x = s.advance(s.initial_state(4), 0.0, 0.01, 100)
    st = LyapunovStepper(s, x, dt=0.01, ortho_every=10, physical=False, t0=1.0, seed=4)
    st.run(50)
    st.reset()
    st.run(500)
    np.testing.assert_allclose(st.exponents, r.exponents, rtol=0, atol=1e-12)
    V = st.vectors
    np.testing.assert_allclose(V.T @ V, np.eye(3), atol=1e-12)


def test_bad_input_is_a_clear_error():
    s = ts.lorenz()
    with pytest.raises(ValueError, match="dt"):
        lyapunov_spectrum(s, dt=-0.1, T=10)
    with pytest.raises(ValueError, match="T must be"):
        lyapunov_spectrum(s, dt=0.01, T=0)
    with pytest.raises(ValueError, match="k"):
        lyapunov_spectrum(s, dt=0.01, T=10, k=4)
    with pytest.raises(ValueError, match="nseg"):
        lyapunov_spectrum(s, dt=0.01, T=10, nseg=0)
    with pytest.raises(ValueError, match="shorter"):
        lyapunov_spectrum(s, dt=0.01, T=0.5, nseg=10)
    with pytest.raises(ValueError, match="x0"):
        lyapunov_spectrum(s, [1.0, 2.0], dt=0.01, T=10)
    with pytest.raises(TypeError, match="missing"):
        lyapunov_spectrum(object(), dt=0.01, T=10)
    with pytest.raises(ValueError, match="non-finite"):
        analysis.qr_positive(np.array([[np.nan, 1.0], [0.0, 1.0]]))


def test_an_annihilated_direction_has_exponent_minus_infinity():
    # a tangent map with a kernel (e.g. one that includes a projection) is no error
    r = lyapunov_spectrum(ts.linear_map(np.diag([2.0, 0.0])), dt=1.0, T=20, physical=False,
                          tangent_transient=2, ortho_every=1, nseg=2)
    assert r.exponents[0] == pytest.approx(math.log(2.0))
    assert r.exponents[1] == -np.inf
