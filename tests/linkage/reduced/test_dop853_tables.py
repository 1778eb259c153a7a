"""The project's DOP853 coefficient tables (linkage.reduced.dop853_tables) are scipy's, and a Runge-Kutta pair of order 8."""

from __future__ import annotations

import numpy as np
import pytest

from linkage.reduced import dop853_tables as T


def test_the_tables_equal_scipys_where_scipy_has_them():
    d = pytest.importorskip("scipy.integrate._ivp.dop853_coefficients")
    n = d.N_STAGES
    assert n == T.N_STAGES
    for ours, theirs in ((T.A, d.A[:n, :n]), (T.B, d.B), (T.C, d.C[:n]), (T.E3, d.E3), (T.E5, d.E5)):
        assert ours.shape == theirs.shape
        np.testing.assert_array_equal(ours, theirs)


def test_the_tables_are_an_explicit_pair_of_order_8_with_two_error_estimators():
    """The DOP853 tables satisfy the order conditions.

    Explicit (A strictly lower triangular), consistent (rows of A sum to c), and B integrates
    t^k exactly up to k = 7 (the quadrature conditions of order 8); the estimators are
    differences of solutions, so their weights sum to zero.
    """
    assert np.all(np.triu(T.A) == 0.0)
    np.testing.assert_allclose(T.A.sum(axis=1), T.C, atol=1e-14)
    for k in range(8):
        assert T.B @ T.C**k == pytest.approx(1.0 / (k + 1), abs=1e-14)
    assert T.E3.sum() == pytest.approx(0.0, abs=1e-14) and T.E5.sum() == pytest.approx(0.0, abs=1e-14)
    for a in (T.A, T.B, T.C, T.E3, T.E5):
        assert a.dtype == np.float64 and a.flags.c_contiguous and not a.flags.writeable
