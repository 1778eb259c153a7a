"""The peers of bench/bench_peers.py (numpy RHS for scipy, symengine RHS for jitcode) integrate the project's equations."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from linkage.registry import make_system

CASES = ("potential", "hinge")


def _system(bench_peers, key):
    name, kw, _title = bench_peers.CASES[key]
    return make_system(name, **kw), kw["mu"], kw["nu"]


@pytest.mark.parametrize("key", CASES)
def test_numpy_peer_rhs_is_the_projects_field_and_jacobian(bench_peers, key):
    s, mu, nu = _system(bench_peers, key)
    rng = np.random.default_rng(0)
    fj = bench_peers.peer_field_jac(key, mu, nu)
    for x in bench_peers.random_states(rng, 20):
        f, J = fj(x)
        np.testing.assert_allclose(f, s.vector_field(x), rtol=1e-14, atol=1e-14)
        np.testing.assert_allclose(J, s.jacobian(x), rtol=1e-13, atol=1e-13)
    _state, var = bench_peers.peer_rhs(key, mu, nu)
    err = bench_peers.rhs_mismatch(s, bench_peers.jit_layout(var), bench_peers.random_states(rng, 20), rng)
    assert err < 1e-13


def test_the_check_sees_a_wrong_peer(bench_peers):
    """A peer with the printed sign of the multiplier (erratum 2) fails the check by far."""
    s, mu, nu = _system(bench_peers, "hinge")
    rng = np.random.default_rng(1)
    fj = bench_peers.peer_field_jac("hinge", mu, nu)

    def wrong(t, y):
        f, J = fj(y[:6])
        f = f.copy()
        f[3:] = 2 * ((mu - nu * y[3:6] ** 2) * y[3:6]) - f[3:]  # M + Lambda sin instead of M - Lambda sin
        return np.concatenate([f, (J @ y[6:].reshape(6, 6)).ravel()])

    err = bench_peers.rhs_mismatch(s, bench_peers.jit_layout(wrong), bench_peers.random_states(rng, 5), rng)
    assert err > 1e-3


@pytest.mark.parametrize("key", CASES)
def test_jitcode_symbolic_rhs_and_its_tangent_equations(bench_peers, jitcode, key):
    """jitcode_lyap's RHS (field + the tangent equations it derives), lambdified: no C compiler needed."""
    s, mu, nu = _system(bench_peers, key)
    ode = bench_peers.make_jitcode_lyap(key, mu, nu)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # "Lambdification handles helpers by plugging them in"
        ode.generate_f_lambda(simplify=False)
    rng = np.random.default_rng(2)
    err = bench_peers.rhs_mismatch(s, lambda y: ode.f(0.0, y), bench_peers.random_states(rng, 10), rng)
    assert err < 1e-13


@pytest.mark.parametrize("key", CASES)
def test_jitcode_compiled_rhs(bench_peers, c_compiler, key):
    """The C code of jitcode equals the project's field and Jacobian.

    The C code jitcode compiles (-O3 -ffast-math; with CSE when sympy is there, as the bench does)
    agrees to round-off too (about a second each).
    """
    s, mu, nu = _system(bench_peers, key)
    ode = bench_peers.make_jitcode_lyap(key, mu, nu)
    bench_peers.compile_jitcode(ode, bench_peers.have_sympy())
    rng = np.random.default_rng(3)
    err = bench_peers.rhs_mismatch(s, lambda y: ode.f(0.0, y), bench_peers.random_states(rng, 10), rng)
    assert err < 1e-12


def test_choose_takes_the_coarsest_setting_that_stays_in_the_class(bench_peers):
    grid = (1, 2, 3, 4, 5, 6, 7)
    errs = dict(zip(grid, (1e-3, 1e-9, 1e-7, 5e-9, 2e-9, 1e-12, 1e-13)))  # 2 is a lucky cancellation
    ch, seen = bench_peers.choose(grid, errs.__getitem__, (1e-8, 1e-11))
    assert ch[1e-8] == (4, 5e-9)
    assert ch[1e-11] is None  # 6 and 7 meet it, but only two in a row
    assert [g for g, _ in seen] == list(grid)
    ch, _ = bench_peers.choose(grid, lambda g: math.inf if g < 3 else 1e-12, (1e-8, 1e-11))
    assert ch == {1e-8: (3, 1e-12), 1e-11: (3, 1e-12)}
