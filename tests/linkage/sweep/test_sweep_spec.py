"""Sweep specification: value lists, the grid, per-point seeds, validation."""

from __future__ import annotations

import numpy as np
import pytest

from linkage.sweep.spec import SweepSpec, parse_values, point_key, point_seed


def test_range_includes_stop_and_is_exact_decimal():
    v = parse_values("0.02:0.6:0.02")
    assert len(v) == 30
    assert v[0] == 0.02 and v[-1] == 0.6
    assert v[2] == 0.06  # not 0.06000000000000001
    assert np.allclose(np.diff(v), 0.02)


def test_lists_and_mixes_are_sorted():
    assert parse_values("0.39,0.06") == (0.06, 0.39)
    assert parse_values("0.02:0.1:0.02, 0.39") == (0.02, 0.04, 0.06, 0.08, 0.1, 0.39)
    assert parse_values("1.5") == (1.5,)
    assert parse_values("-1,0") == (-1.0, 0.0)


@pytest.mark.parametrize("text", ["", " ", "a", "1:0:0.1", "0:1:0", "0:1:-0.1", "nan", "inf,1",
                                  "0.1,0.1", "0:1", "0:1:0.5:1", "0:0.2:0.1,0.1"])
def test_bad_values_raise_naming_the_option(text):
    with pytest.raises(ValueError, match="--values"):
        parse_values(text, "--values")


def test_point_seed_depends_only_on_sweep_seed_and_point():
    a = point_seed(0, {"mu": 0.06})
    assert a == point_seed(0, {"mu": 0.06})
    assert a != point_seed(1, {"mu": 0.06})
    assert a != point_seed(0, {"mu": 0.08})
    assert point_seed(0, {"mu": 0.06, "nu": 1.5}) == point_seed(0, {"nu": 1.5, "mu": 0.06})
    assert point_seed(0, {"mu": 0.06}) != point_seed(0, {"nu": 0.06})
    assert 0 <= a < 2**31
    # the same point in two different grids gets the same seed
    s1 = SweepSpec("hinge", "energy", ("mu",), (parse_values("0.02:0.6:0.02"),), seed=7)
    s2 = SweepSpec("hinge", "energy", ("mu",), (parse_values("0.06,0.4"),), seed=7)
    seeds1 = {p.key: p.seed for p in s1.points()}
    for p in s2.points():
        assert seeds1[p.key] == p.seed
    assert len(set(seeds1.values())) == len(seeds1)


def test_grid_of_two_parameters():
    s = SweepSpec("hinge", "lyapunov", ("mu", "nu"), ((0.1, 0.2, 0.3), (1.0, 1.5)),
                  fixed={"torque": "self"})
    pts = s.points()
    assert s.shape == (3, 2) and len(pts) == 6
    assert pts[1].index == (0, 1) and pts[1].params == {"mu": 0.1, "nu": 1.5}
    assert pts[1].key == point_key({"mu": 0.1, "nu": 1.5}) == "mu=0.1,nu=1.5"
    assert len({p.key for p in pts}) == 6
    assert SweepSpec.from_dict(s.to_dict()) == s
    assert s.settings["ortho_every"] is None and s.settings["blocks"] == 10  # None: the system's


@pytest.mark.parametrize("kwargs, match", [
    ({"quantity": "power"}, "quantity"),
    ({"params": ("torque",)}, "cannot be swept"),
    ({"params": ("mu", "mu"), "values": ((0.1,), (0.2,))}, "--param2 must differ"),
    ({"params": ("mu", "nu", "r"), "values": ((0.1,), (0.2,), (0.1,))}, "one or two"),
    ({"fixed": {"mu": 0.1}}, "swept and also fixed"),
    ({"seed": -1}, "--seed"),
    ({"settings": {"every": 10, "bins": 3}}, "does not apply"),
    ({"settings": {"blocks": 1}}, "--blocks"),
    ({"settings": {"dt": 0.0}}, "--dt"),
    ({"settings": {"T": float("nan")}}, "--T"),
    ({"values": ((0.2, 0.1, 0.2),)}, "distinct"),
    ({"factory": "nofunction"}, "factory"),
])
def test_bad_spec_raises(kwargs, match):
    base = {"system": "hinge", "quantity": "energy", "params": ("mu",), "values": ((0.1, 0.2),)}
    with pytest.raises(ValueError, match=match):
        SweepSpec(**{**base, **kwargs})


def test_ortho_every_default_is_the_systems_qr_interval_in_time():
    """ortho_every = None resolves to max(10, round(ortho_time / dt)): 100 engine steps for the twin's 0.1."""
    from types import SimpleNamespace

    from linkage.sweep.tasks import resolved_settings

    spec = SweepSpec("hinge", "lyapunov", ("mu",), ((0.1, 0.2),), fixed={"torque": "self"})
    twin_like = SimpleNamespace(default_dt=1e-3, ortho_time=0.1)
    assert resolved_settings(spec, twin_like)["ortho_every"] == 100
    assert resolved_settings(spec, SimpleNamespace(default_dt=0.02))["ortho_every"] == 10
    given = SweepSpec("hinge", "angles", ("mu",), ((0.1,),), fixed={"torque": "self"},
                      settings={"ortho_every": 7})
    assert resolved_settings(given, twin_like)["ortho_every"] == 7
