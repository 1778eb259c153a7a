"""The ngspice run against the netlist's equations (23)/(24) from the same state: one setting here, the study under slow."""

from __future__ import annotations

import numpy as np
import pytest
from spice_helpers import requires_ngspice

from linkage.electronic import Generator
from linkage.electronic.convergence import (
    HORIZON,
    START_TRANSIENT,
    convergence_study,
    reference_state,
    run_error,
)


def test_the_idealised_netlist_equations_are_27_through_25(start):
    """A0 -> inf, the polynomial element: the reference equations (23)/(24) are (27) itself."""
    from linkage.reduced import make_reduced

    gen = Generator(overrides={"A0": 1e12}, variants={"nle": "poly"})
    ref = reference_state(gen, start, START_TRANSIENT, HORIZON)
    c = make_reduced("circuit", **{k: gen.equations[k] for k in ("mu", "nu", "gamma", "Omega")})
    x27 = c.advance(start, START_TRANSIENT, 0.0005, round(HORIZON / 0.0005))
    assert np.abs(ref[:7] - x27).max() < 1e-8
    # the demodulator at rest follows (1/2)(cos, sin) theta, lagging by RLP CLP = 0.5 tau
    lag = ref[:3] - 0.5 * ref[3:6]
    assert np.abs(np.arctan2(ref[10:13], ref[7:10]) - np.angle(np.exp(1j * lag))).max() < 0.1


@requires_ngspice
def test_the_default_setting_follows_the_equations(start):
    """Tmax = 1 us, reltol = 1e-3: 2.3e-5 (theta, u, w) and 1.3e-4 V (demodulator) after 5 tau, measured."""
    gen = Generator(variants={"nle": "poly"})
    r = run_error(gen, start, START_TRANSIENT, HORIZON, reference_state(gen, start, START_TRANSIENT, HORIZON))
    assert r["err"] < 5e-5
    assert r["err_demod"] < 3e-4
    assert r["timepoints"] < 1.02 * HORIZON * gen.norm.t0 / gen.tmax + 10  # the step is tmax throughout


@requires_ngspice
@pytest.mark.slow
def test_convergence_in_tmax_is_second_order_and_reltol_matters_only_at_small_steps():
    s = convergence_study()
    orders = [r["order_err"] for r in s["tmax_sweep"][1:]]
    assert all(1.8 < o < 2.3 for o in orders), orders
    assert s["tmax_sweep"][-1]["err"] < 5e-7
    coarse, fine = s["reltol_sweep"]
    assert fine[0]["err"] > 5 * fine[1]["err"]                       # reltol 1e-3 -> 1e-4 at tmax = 0.125 us
    assert fine[-1]["err"] == pytest.approx(fine[1]["err"], rel=0.2)  # then the step sets the error
    assert min(r["err"] for r in coarse) > 0.3 * coarse[0]["err"]    # at tmax = 1 us reltol does not help
    assert s["model"]["ideal_vs_27"] < 1e-8
