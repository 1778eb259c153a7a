"""The electronic twin at (30) side by side with (27): <u^2>, std, mean W, the distribution of G."""

from __future__ import annotations

import numpy as np
import pytest
from spice_helpers import requires_ngspice

from linkage.electronic.statistics import statistics_comparison

pytestmark = requires_ngspice


def test_a_short_run_agrees_with_27():
    """2 x 500 tau of ngspice (~6 s on 2 cores) against 2 x 5000 tau of (27).

    W and u: within 4.5 of the runs' own error bars (jackknife over 10 segments of 100 tau, ~10
    correlation times of W), so that the comparisons together fail by chance less than once in
    10^4 runs, and the means within 12 % (their errors at this length are 2-3 %). G cannot be
    compared at this length: its correlation time is 200-1000 tau, and over 1000-tau windows of
    (27) its std ranges 0.03-0.09 and its 5 % quantile -0.4..0.1 (measured). So only what a run
    off the surface would fail: std G below 0.25 (uniform angles: sqrt(3/2) = 1.22) and 99 % of
    the samples within |G| < 0.6.
    """
    r = statistics_comparison(T_spice=500.0, T_27=5000.0, chains=2, nseg=10)
    a, b, z = r["spice"], r["circuit"], r["comparison"]["z"]
    keys = ("u1_sq", "u_sq", "u1_std", "W_mean", "W_std")
    bad = {k: round(z[k], 2) for k in keys if abs(z[k]) > 4.5}
    assert not bad, f"z-scores beyond 4.5: {bad}"
    for key in ("W_mean", "u_sq", "u1_sq"):
        assert a[key][0] == pytest.approx(b[key][0], rel=0.12), key
    assert a["W_mean"][0] == pytest.approx(0.042, rel=0.12)  # the prototype's and (27)'s mean W
    assert a["u1_sq"][0] == pytest.approx(0.028, rel=0.2)
    assert a["G_std"][0] < 0.25 and a["G_demod_std"][0] < 0.25
    dens = np.asarray(a["hist_G"][0])
    edges = np.linspace(-0.5, 0.5, len(dens) + 1)
    assert np.sum(dens * np.diff(edges)) > 0.99  # the histogram spans |G| < 0.5


@pytest.mark.slow
def test_the_long_runs_agree_with_27():
    """8 x 5000 tau of ngspice (~2-4 min on 2 cores) against 8 x 20000 tau of (27), the orbits as blocks.

    Every statistic within 3.5 sigma, the G histograms within chi^2 per bin < 2.
    """
    r = statistics_comparison(T_spice=5000.0, T_27=20000.0, chains=8, nseg=8)
    z = r["comparison"]["z"]
    bad = {k: round(v, 2) for k, v in z.items() if abs(v) > 3.5}
    assert not bad, f"z-scores beyond 3.5: {bad}"
    assert r["comparison"]["hist_G_chi2"] / r["comparison"]["hist_G_bins"] < 2
    assert r["spice"]["W_mean"][1] < 0.01 * r["spice"]["W_mean"][0]
