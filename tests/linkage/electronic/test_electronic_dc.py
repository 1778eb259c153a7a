"""The nonlinear element's simulated DC characteristic (ngspice .dc) against alpha U + beta U^3 (Fig. 16)."""

from __future__ import annotations

import pytest
from spice_helpers import requires_ngspice

from linkage.electronic.dc import dc_check, dc_sweep, fit_cubic

pytestmark = requires_ngspice


def test_the_pair_is_alpha_u_plus_beta_u3_over_the_working_range():
    r = dc_check()
    # ngspice's diode equals the model's formula (constants, gmin) to round-off
    assert r["formula_rel_dev"] < 1e-12
    # the Taylor coefficients are the paper's (erratum 7)
    assert r["alpha_taylor"] == pytest.approx(1 / 2602, rel=1e-9)
    assert r["beta_taylor"] == pytest.approx(0.035, rel=1e-9)
    # a least-squares cubic over |U| <= 10 mV: alpha to 1e-5; beta absorbs the U^5 term of sinh,
    # (U/(N Vt))^2 / 20 = 2.7e-3 at 10 mV, hence ~0.3 %
    assert r["alpha_fit"] == pytest.approx(1 / 2602, rel=1e-5)
    assert r["beta_fit"] == pytest.approx(0.035, rel=5e-3)
    # and alpha U + beta U^3 reproduces the simulated current to 3e-5 of its largest value
    assert r["cubic_rel_dev"] < 3e-5


def test_the_temperature_law_is_ngspices():
    """At 35 C the simulated pair still follows the Python side's temperature law (note 10)."""
    r = dc_check(temp=35.0)
    assert r["formula_rel_dev"] < 1e-12
    assert r["alpha_taylor"] > 1.9 / 2602  # alpha doubles between 27 and 35 C


def test_the_printed_alpha_is_far_from_the_simulated_characteristic():
    U, cur = dc_sweep(umin=-0.01, umax=0.01, ustep=5e-4)
    fit = fit_cubic(U, cur)
    assert fit.alpha < 0.0039 / 9  # the caption's 0.0039 S is a 256 ohm element, ten times too steep
