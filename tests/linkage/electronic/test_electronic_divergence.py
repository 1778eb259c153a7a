"""The largest exponent from the divergence of nearby runs: checked on (27) against Benettin's tangent method, then on ngspice."""

from __future__ import annotations

import pytest
from spice_helpers import requires_ngspice

import analysis
from linkage.electronic import largest_exponent


def test_on_27_it_gives_benettins_exponent():
    from linkage.reduced import make_reduced

    s = make_reduced("circuit")
    fd = largest_exponent(s, T=1500.0, interval=5.0, d0=1e-4, dt=0.005, chains=2, transient=300.0)
    ly = analysis.lyapunov_spectrum(s, dt=0.005, T=1500.0, transient=300.0, seed=0)
    assert fd.lam == pytest.approx(ly.exponents[0], abs=4 * (fd.stderr**2 + ly.stderr[0] ** 2) ** 0.5)
    assert 0.12 < fd.lam < 0.16 and fd.stderr < 0.01
    # the result does not depend on the separation over three decades
    small = largest_exponent(s, T=1500.0, interval=5.0, d0=1e-6, dt=0.005, chains=2, transient=300.0)
    assert small.lam == pytest.approx(fd.lam, abs=2e-3)


@requires_ngspice
def test_a_short_ngspice_estimate_is_positive():
    from linkage.electronic import make_circuit_spice

    r = largest_exponent(make_circuit_spice(), T=100.0, interval=5.0, chains=2)
    assert r.log_growth.shape == (2, 20)
    assert 0.05 < r.lam < 0.25  # (27): 0.140; 200 tau of data: +-0.01


@requires_ngspice
@pytest.mark.slow
def test_the_ngspice_exponent_is_that_of_27():
    from linkage.electronic import make_circuit_spice
    from linkage.reduced import make_reduced

    r = largest_exponent(make_circuit_spice(), T=1500.0, interval=5.0, chains=2)
    ly = analysis.lyapunov_spectrum(make_reduced("circuit"), dt=0.005, T=20000.0, transient=300.0)
    assert r.lam == pytest.approx(ly.exponents[0], abs=3.5 * (r.stderr**2 + ly.stderr[0] ** 2) ** 0.5)
    assert r.stderr < 0.01
