"""Periodic orbits by Newton shooting and Floquet exponents of limit cycles with known answers."""

import math

import numpy as np
import pytest
import testsystems as ts

from analysis import (
    distance_to_orbit,
    floquet_exponents,
    floquet_spectrum,
    periodic_orbit,
    stability_threshold,
)

A, W, B = 1.0, 2.0, 0.5  # Stuart-Landau: z' = (a + i w) z - (1 + i b)|z|^2 z
T_SL = 2 * math.pi / (W - B * A)


def test_stuart_landau_cycle_period_and_exponents_from_a_poor_guess():
    s = ts.stuart_landau(A, W, B)
    orb = periodic_orbit(s, [1.3, 0.2], 1.15 * T_SL, dt=0.002)
    assert orb.converged and orb.iterations < 15
    assert orb.T == pytest.approx(T_SL, rel=1e-9)
    assert np.hypot(*orb.x0) == pytest.approx(math.sqrt(A), abs=1e-9)
    f = floquet_spectrum(s, orb)
    np.testing.assert_allclose(f.exponents, [0.0, -2 * A], atol=1e-7)
    assert f.trivial == 0 and f.leading == pytest.approx(-2 * A, abs=1e-7)


def test_wrapped_angle_coordinate_of_a_rotation():
    s = ts.stuart_landau_polar(A, W, B)
    f = floquet_exponents(s, [0.8, 1.0], 0.9 * T_SL, dt=0.002, wrap=[1])
    assert f.orbit.T == pytest.approx(T_SL, rel=1e-9)
    np.testing.assert_allclose(np.sort(f.exponents), [-2 * A, 0.0], atol=1e-7)
    # without wrapping, the 2 pi shift of the angle is no periodic orbit
    assert not periodic_orbit(s, [0.8, 1.0], 0.9 * T_SL, dt=0.002, maxiter=5).converged


def test_forced_oscillator_steady_state_is_found_and_decays_at_gamma():
    g, w0, F, Om = 0.1, 1.0, 1.0, 1.4
    s = ts.forced_oscillator(g, w0, F, Om)
    f = floquet_exponents(s, [0.0, 0.0], 2 * math.pi / Om, dt=0.002)
    Z = F / (w0**2 - Om**2 + 2j * g * Om)
    np.testing.assert_allclose(f.orbit.x0, [Z.real, (1j * Om * Z).real], atol=1e-9)
    assert f.trivial is None  # non-autonomous: no phase direction
    np.testing.assert_allclose(f.exponents, [-g, -g], atol=1e-9)


def test_stability_threshold_locates_the_sign_change():
    def leading(gamma):
        s = ts.forced_oscillator(gamma, 1.0, 1.0, 1.4)
        return floquet_exponents(s, [0.0, 0.0], 2 * math.pi / 1.4, dt=0.005).leading

    g0 = stability_threshold(lambda g: -leading(g), -0.2, 0.3, xtol=1e-12)  # -leading = gamma
    assert g0 == pytest.approx(0.0, abs=1e-9)
    with pytest.raises(ValueError, match="same sign"):
        stability_threshold(lambda g: -leading(g), 0.1, 0.3)


def test_distance_to_orbit_wraps_angles():
    s = ts.stuart_landau_polar(A, W, B)
    orb = periodic_orbit(s, [1.0, 0.0], T_SL, dt=0.002, wrap=[1])
    X = orb.sample(s, 300)
    assert X.shape == (300, 2)
    assert np.max(distance_to_orbit(X[::7], X, wrap=[1])) == 0.0
    far = np.array([[1.5, 0.3 + 2 * math.pi]])
    assert distance_to_orbit(far, X, wrap=[1])[0] == pytest.approx(0.5, abs=2e-4)  # sample spacing 0.021


def test_bad_input_is_a_clear_error():
    s = ts.stuart_landau(A, W, B)
    with pytest.raises(ValueError, match="dt"):
        periodic_orbit(s, [1.0, 0.0], T_SL)
    with pytest.raises(ValueError, match="T"):
        periodic_orbit(s, [1.0, 0.0], -1.0, dt=0.01)
    with pytest.raises(ValueError, match="wrap"):
        periodic_orbit(s, [1.0, 0.0], T_SL, dt=0.01, wrap=[5])
    with pytest.raises(ValueError, match="no periodic orbit"):
        floquet_exponents(ts.stuart_landau_polar(A, W, B), [0.5, 1.0], T_SL, dt=0.01, wrap=[1], maxiter=1)
