"""The analysis tools' compiled fast path (``tangent_qr``) against their generic loop, on the reduced systems.

Both paths run in this process on the same orbit and frame: the fast one differs only in the
order of round-off (Gram-Schmidt against Householder, chunked calls), which the chaotic orbit
amplifies by about exp(lambda T); the runs are short enough (lambda T < 10) for tolerances of
1e-9 to be far above it and far below the error bars (1e-2).
"""

from __future__ import annotations

import numpy as np
import pytest

import analysis
from linkage.reduced import make_reduced


class Generic:
    """The same system without ``tangent_qr``: the tools take their generic loop."""

    def __init__(self, s):
        self._s = s

    def __getattr__(self, name):
        if name == "tangent_qr":
            raise AttributeError(name)
        return getattr(self._s, name)


CASES = [
    ("hinge", {"torque": "energy", "mu": 0.12, "nu": 1.5}, {}),
    ("hinge", {"torque": "self"}, {"project_tangent": False}),
    ("hinge", {"torque": "self"}, {"project": False, "on_drift": "warn", "drift_tol": 1.0}),
    ("exact", {"torque": "self", "r": 0.1}, {}),
    ("potential", {"mu": 0.39, "nu": 1.5}, {}),
    ("circuit", {}, {}),
]
IDS = ["hinge-energy", "hinge-unprojected-tangent", "hinge-unprojected", "exact", "potential", "circuit"]


@pytest.fixture(params=CASES, ids=IDS)
def pair(request):
    """(fast system, the same behind Generic, x0 on the attractor's neighbourhood)."""
    name, kw, opts = request.param
    s = make_reduced(name, **kw, **opts)
    x0 = s.advance(s.initial_state(1), 0.0, s.default_dt, 2000)
    return s, Generic(s), x0


def test_lyapunov_fast_path_equals_the_generic_loop(pair):
    s, g, x0 = pair
    kw = dict(dt=s.default_dt, T=40 * s.default_dt * 10, nseg=4, tangent_transient=2.0, record_every=7)
    for physical in (True, False):
        a = analysis.lyapunov_spectrum(s, x0, physical=physical, **kw)
        b = analysis.lyapunov_spectrum(g, x0, physical=physical, **kw)
        # directions the projection annihilates: -inf, or round-off growing at ~log(1e-16)/tau
        fin = b.exponents > -50
        np.testing.assert_array_equal(a.exponents > -50, fin)
        np.testing.assert_allclose(a.exponents[fin], b.exponents[fin], rtol=0, atol=1e-9)
        np.testing.assert_allclose(a.segments[:, fin], b.segments[:, fin], rtol=0, atol=1e-9)
        np.testing.assert_allclose(a.running_t, b.running_t, rtol=1e-12)
        np.testing.assert_allclose(a.x_final, b.x_final, rtol=0, atol=1e-10)
        assert a.mean_divergence == pytest.approx(b.mean_divergence, abs=1e-10)
        assert a.T == b.T and a.complete


def test_fast_spectrum_sums_to_the_mean_divergence():
    """Full spectrum of the unconstrained potential model (a flow): sum of exponents = mean trace of J."""
    s = make_reduced("potential", mu=0.39, nu=1.5)
    x0 = s.advance(s.initial_state(0), 0.0, 0.02, 5000)
    r = analysis.lyapunov_spectrum(s, x0, dt=0.02, T=400.0, physical=False)
    assert r.mean_divergence < -0.5      # strongly dissipative: the check is not 0 = 0
    assert r.exponents.sum() == pytest.approx(r.mean_divergence, abs=2e-3)
    assert abs(r.exponents[1]) < 4 * r.stderr[1] + 0.01   # the flow's zero exponent


def test_angles_fast_path_equals_the_generic_loop(pair):
    s, g, x0 = pair
    kw = dict(dt=s.default_dt, T=30 * s.default_dt * 10, every=10, forward_transient=2.0,
              backward_transient=2.0, checkpoint=7)
    for physical in (True, False):
        a = analysis.hyperbolicity_angles(s, x0, physical=physical, **kw)
        b = analysis.hyperbolicity_angles(g, x0, physical=physical, **kw)
        np.testing.assert_allclose(a.phi, b.phi, rtol=0, atol=1e-9)
        np.testing.assert_allclose(a.t, b.t, rtol=1e-12)
        assert a.lambda1_forward == pytest.approx(b.lambda1_forward, abs=1e-9)
        assert a.lambda1_adjoint == pytest.approx(b.lambda1_adjoint, abs=1e-9)


def test_clv_fast_path_equals_the_generic_loop(pair):
    s, g, x0 = pair
    if not s.constrained and s.dim == 7:
        pytest.skip("circuit: covered by the other cases (7 vectors, same code)")
    kw = dict(dt=s.default_dt, T=30 * s.default_dt * 10, every=10, forward_transient=2.0,
              backward_transient=2.0, checkpoint=9)
    a = analysis.covariant_lyapunov_vectors(s, x0, **kw)
    b = analysis.covariant_lyapunov_vectors(g, x0, **kw)
    np.testing.assert_allclose(a.exponents, b.exponents, rtol=0, atol=1e-9)
    np.testing.assert_allclose(a.pair_angles, b.pair_angles, rtol=0, atol=1e-8)
    np.testing.assert_allclose(a.split_angles, b.split_angles, rtol=0, atol=1e-8)
    part = analysis.covariant_lyapunov_vectors(s, x0, k=2, **kw)
    ref = analysis.covariant_lyapunov_vectors(g, x0, k=2, **kw)
    np.testing.assert_allclose(part.pair_angles, ref.pair_angles, rtol=0, atol=1e-8)


def test_store_vectors_takes_the_generic_loop_and_agrees():
    s = make_reduced("hinge", torque="energy", mu=0.12, nu=1.5)
    x0 = s.advance(s.initial_state(1), 0.0, s.default_dt, 2000)
    kw = dict(dt=s.default_dt, T=3.0, every=10, forward_transient=1.0, backward_transient=1.0)
    a = analysis.covariant_lyapunov_vectors(s, x0, store_vectors=True, **kw)
    b = analysis.covariant_lyapunov_vectors(s, x0, **kw)
    assert a.vectors is not None and b.vectors is None
    np.testing.assert_allclose(a.pair_angles, b.pair_angles, rtol=0, atol=1e-8)


def test_fast_path_reports_progress_and_refuses_blow_up():
    s = make_reduced("potential", mu=0.39, nu=1.5)
    seen = []
    analysis.lyapunov_spectrum(s, dt=0.02, T=60.0, progress=lambda d, t: seen.append((d, t)))
    assert seen and seen[-1][0] == seen[-1][1] and len(seen) >= 2
    with pytest.raises(ValueError, match=r"non-finite|reduce dt"):
        analysis.lyapunov_spectrum(s, dt=5.0, T=500.0, ortho_every=1)
