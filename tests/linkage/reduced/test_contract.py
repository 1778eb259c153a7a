"""The contract of docs/CONTRIBUTING.md: a reduced system added by its steps alone, outside the package, runs everywhere.

The toy (toy_rotators.py, in this folder) follows "Adding a reduced system": step 1, its
``SystemInfo`` in ``linkage.catalog.SYSTEM_INFO`` (here with monkeypatch, not in the package's
file); step 2, its field module, which builds its kernels and registers its ``SystemDef`` when
imported; step 3, this test; step 4 would be its documentation. No file of the package is touched.
"""

from __future__ import annotations

import importlib
import math
import sys

import numpy as np
import pytest

import analysis
from analysis.system import check_system
from linkage import catalog
from linkage.reduced import lookup, make_reduced, names, sysdef
from linkage.registry import make_system

TOY = "toy-rotators"


@pytest.fixture(scope="module")
def toy():
    """Steps 1 and 2: the catalog entry, then the field module (which registers itself)."""
    mp = pytest.MonkeyPatch()
    sys.modules.pop("toy_rotators", None)
    module = importlib.import_module("toy_rotators")
    mp.setitem(catalog.SYSTEM_INFO, TOY, module.INFO)
    yield module
    mp.undo()
    sysdef.unregister(TOY)


def test_every_catalog_reduced_system_is_registered_with_the_catalogs_state():
    registered = set(names()) - {TOY}
    assert registered == set(catalog.REDUCED_SYSTEMS)
    for name in catalog.REDUCED_SYSTEMS:
        d = lookup(name)
        assert d.state == catalog.SYSTEM_INFO[name].state, name
        s = make_reduced(name)
        assert s.name == name and s.dim == d.dim
        assert s.constrained == (name in catalog.CONSTRAINED_SYSTEMS), name
        assert set(s.params) <= d.accepts and set(d.params) <= set(catalog.PARAMETERS), name


def test_the_toy_is_built_by_name_with_the_common_parameters(toy):
    s = make_system(TOY)
    check_system(s)
    assert s.params == {"torque": "self", "mu": catalog.PAPER_MU["self"], "nu": catalog.PAPER_NU}
    assert (s.dim, s.phys_dim, s.constrained, s.autonomous, s.default_dt) == (6, 6, False, True, 0.02)
    assert make_system(TOY, torque="energy", mu=0.3, nu=1.0).params == {"torque": "energy", "mu": 0.3, "nu": 1.0}
    assert make_system(TOY, torque="none", W=0.7).params == {"torque": "none", "W": 0.7}
    # what does not apply, and bad values, are refused by name (the checks every system shares)
    with pytest.raises(TypeError, match="r"):
        make_system(TOY, r=0.1)
    with pytest.raises(TypeError, match="mu"):
        make_system(TOY, torque="none", mu=0.1)
    with pytest.raises(ValueError, match="nu"):
        make_system(TOY, nu=0.0)          # the toy's own range: nu > 0
    with pytest.raises(ValueError, match="mu"):
        make_system(TOY, mu=math.inf)
    with pytest.raises(ValueError, match="torque"):
        make_system(TOY, torque="lots")


def test_without_its_catalog_entry_the_registry_refuses_it(toy, monkeypatch):
    monkeypatch.delitem(catalog.SYSTEM_INFO, TOY)
    with pytest.raises(ValueError, match="unknown system"):
        make_system(TOY)
    assert make_reduced(TOY).name == TOY   # the reduced layer itself knows it


def test_the_toy_advances_and_its_tangent_map_is_the_derivative_of_advance(toy):
    s = make_system(TOY, torque="self", mu=0.5, nu=0.5)
    x = s.advance(s.initial_state(1), 0.0, s.default_dt, 100)
    np.testing.assert_array_equal(s.initial_state(1), s.initial_state(1))
    X = s.trajectory(x, 0.0, s.default_dt, 3, 10)
    y = x
    for k in range(3):
        y = s.advance(y, 10 * k * s.default_dt, s.default_dt, 10)
        np.testing.assert_allclose(y, X[k], rtol=0, atol=1e-13)
    n, dt, h = 40, s.default_dt, 1e-6
    x1, V = s.advance_tangent(x, 0.0, dt, n, np.eye(6))
    np.testing.assert_array_equal(x1, s.advance(x, 0.0, dt, n))
    Vfd = np.column_stack([(s.advance(x + h * e, 0.0, dt, n) - s.advance(x - h * e, 0.0, dt, n)) / (2 * h)
                           for e in np.eye(6)])
    assert np.max(np.abs(V - Vfd)) < 1e-7 * max(1.0, np.abs(V).max())
    J = s.jacobian(x)
    Jfd = np.column_stack([(s.vector_field(x + h * e) - s.vector_field(x - h * e)) / (2 * h) for e in np.eye(6)])
    np.testing.assert_allclose(J, Jfd, atol=1e-8 * max(1.0, np.abs(J).max()))


def test_the_toys_lyapunov_spectrum_has_the_properties_of_its_flow(toy):
    """The toy system's exponents: Hamiltonian pairs, or Liouville's sum.

    Without torque the field is divergence-free and Hamiltonian: the six exponents sum to zero
    and come in pairs +-lambda; with a law their sum is the mean divergence (Liouville).
    """
    s = make_system(TOY, torque="none", W=1.0)
    lya = analysis.lyapunov_spectrum(s, dt=s.default_dt, T=400.0, transient=10.0)
    e = lya.exponents
    assert e.shape == (6,) and e[0] > 0.01                      # it moves chaotically
    assert lya.mean_divergence == 0.0
    assert abs(e.sum()) < 1e-8          # RK4's step has det 1 + O(dt^5), not 1: measured 9e-10
    np.testing.assert_allclose(e + e[::-1], 0.0, atol=5 * lya.stderr.max() + 1e-3)
    d = make_system(TOY, torque="self", mu=0.3, nu=1.0)
    lya = analysis.lyapunov_spectrum(d, dt=d.default_dt, T=200.0, transient=50.0)
    assert lya.mean_divergence < 0
    assert lya.exponents.sum() == pytest.approx(lya.mean_divergence, rel=0.05)


def test_a_definition_is_checked_when_registered(toy):
    good = lookup(TOY)
    with pytest.raises(ValueError, match="registered already"):
        sysdef.register(sysdef.SystemDef(TOY, good.state, params=good.params, laws=good.laws, torque="self",
                                         kernels=good.kernels, default_dt=good.default_dt,
                                         initial_state=good.initial_state))
    for kw, word in (({"params": ("bogus",)}, "PARAMETERS"), ({"params": ("gamma",)}, "default"),
                     ({"params": ("r",), "defaults": {"r": 0.1}}, "together"),
                     ({"laws": ("self",), "torque": "energy"}, "laws"),
                     ({"state": ("a", "b")}, "state")):
        fields = {"name": "toy-bad" if "state" not in kw else TOY, "state": good.state, "kernels": good.kernels,
                  "default_dt": good.default_dt, "initial_state": good.initial_state, **kw}
        with pytest.raises(ValueError, match=word):
            sysdef.SystemDef(**fields).validate()
