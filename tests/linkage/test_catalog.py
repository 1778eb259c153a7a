"""The catalog (linkage.catalog) is consistent: names, flags, codes, ranges and defaults agree with each other."""

from __future__ import annotations

import math

import numpy as np
import pytest

from linkage import catalog


def test_laws_have_unique_codes_and_a_default_gain():
    codes = [law.code for law in catalog.LAWS.values()]
    assert sorted(codes) == list(range(len(codes)))
    assert set(catalog.PAPER_MU) == set(catalog.LAWS) and catalog.PAPER_MU["none"] == 0.0
    assert set(catalog.DRIVING_LAWS) <= set(catalog.LAWS)
    assert all(catalog.LAWS[n].name == n for n in catalog.LAWS)


def test_systems_and_their_states():
    assert catalog.SYSTEMS == tuple(catalog.SYSTEM_INFO)
    assert all(info.name == n and len(info.state) in (6, 7) for n, info in catalog.SYSTEM_INFO.items()
               if n != "circuit-spice")
    # the electronic twin: the state of (27) and the demodulator's six outputs
    spice = catalog.SYSTEM_INFO["circuit-spice"].state
    assert spice[:7] == catalog.SYSTEM_INFO["circuit"].state and len(spice) == 13
    assert set(catalog.CONSTRAINED_SYSTEMS) <= set(catalog.REDUCED_SYSTEMS)
    assert set(catalog.TWIN_SYSTEMS).isdisjoint(catalog.REDUCED_SYSTEMS)
    assert set(catalog.NO_TANGENT_SYSTEMS) <= set(catalog.SYSTEMS)
    assert "massive" in catalog.REDUCED_SYSTEMS and "massive" in catalog.CONSTRAINED_SYSTEMS


def test_parameters_flags_and_ranges():
    for name, p in catalog.PARAMETERS.items():
        assert p.name == name and p.flag == "--" + name.replace("_", "-"), name
        assert p.unit and p.help
    assert catalog.COMMON == tuple(catalog.PARAMETERS)
    for name in ("rod_radius", "disk_inertia"):
        assert name in catalog.PARAMETERS
    # the defaults lie in their parameter's range
    for name, v in (("W", catalog.W_DEFAULT), ("nu", catalog.PAPER_NU), ("r", catalog.R_PIN_DEFAULT),
                    ("R", catalog.R_ROD_DEFAULT), ("rod_mass", catalog.ROD_MASS_DEFAULT),
                    ("rod_radius", catalog.ROD_RADIUS_DEFAULT), ("disk_inertia", catalog.DISK_INERTIA_DEFAULT),
                    *catalog.CIRCUIT_DEFAULTS.items()):
        assert catalog.PARAMETERS[name].check(v) == v


@pytest.mark.parametrize("value, error", [(True, TypeError), ("1", TypeError), (None, TypeError), ([1.0], TypeError),
                                          (np.bool_(True), TypeError), (math.nan, ValueError),
                                          (-math.inf, ValueError)])
def test_parameter_check_refuses_with_the_name(value, error):
    with pytest.raises(error, match="disk_inertia"):
        catalog.PARAMETERS["disk_inertia"].check(value)


def test_parameter_check_bounds():
    rod_mass, inertia = catalog.PARAMETERS["rod_mass"], catalog.PARAMETERS["disk_inertia"]
    assert rod_mass.check(0) == 0.0 and rod_mass.check(np.float32(0.5)) == float(np.float32(0.5))
    assert inertia.check(np.int64(2)) == 2.0
    with pytest.raises(ValueError, match=r"disk_inertia must be > 0"):
        inertia.check(0.0)
    with pytest.raises(ValueError, match=r"rod_mass must be >= 0"):
        rod_mass.check(-1e-9)
