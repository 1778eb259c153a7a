"""Fuzz the Python API with drawn values (valid, extreme, non-finite, of the wrong type).

Fuzzed: ``make_system`` for every system, ``advance``, and the public functions of
``linkage.geometry``.

Property of every call: it raises ``ValueError``/``TypeError`` whose message names an argument
that was given (or the parameter a default clashes with), or it returns finite numbers of the
documented shape; and it ends within a time budget (an invalid huge step count is refused, not
run). Any other exception (IndexError, OverflowError, a numba typing error, ...) fails.
"""

from __future__ import annotations

import functools
import math
import os

import numpy as np
import pytest
from fuzz_helpers import (
    BAD_NUMBERS,
    NAN,
    SLOW,
    WRONG_TYPES,
    anything,
    bad_number,
    examples,
    is_finite_array,
    names_one_of,
    time_budget,
    wrong_type,
)
from hypothesis import given
from hypothesis import strategies as st

from linkage import geometry as geo
from linkage.electronic import INSTALL_HINT, have_ngspice
from linkage.registry import SYSTEMS as ALL_SYSTEMS
from linkage.registry import make_system

#: The electronic twin runs one ngspice process per call (~0.1 s each, too slow for hundreds of
#: draws): its input checks are tested in tests/linkage/electronic/test_electronic_system.py, and
#: here only the refusals that come before any run (huge step counts), where ngspice is installed.
SPICE = "circuit-spice"
SYSTEMS = tuple(n for n in ALL_SYSTEMS if n != SPICE)
WITH_SPICE = (*SYSTEMS, pytest.param(SPICE, marks=pytest.mark.skipif(not have_ngspice(), reason=INSTALL_HINT)))
REDUCED = tuple(n for n in SYSTEMS if n != "twin")
#: The keywords each system takes (README "The systems", docs/systems.md, docs/twin.md).
APPLIES = {
    "geodesic": ("torque", "W"),
    "hinge": ("torque", "mu", "nu", "W"),
    "exact": ("torque", "mu", "nu", "W", "r", "R"),
    "massive": ("torque", "mu", "nu", "W", "r", "R", "rod_mass", "rod_radius", "disk_inertia"),
    "potential": ("torque", "mu", "nu", "W"),
    "circuit": ("mu", "nu", "gamma", "Omega"),
    "circuit-averaged": ("mu", "nu", "gamma"),
    "twin": ("torque", "mu", "nu", "W", "r", "R", "rod_mass", "rod_radius", "disk_inertia",
             "regularizer"),
}
COMMON = ("torque", "mu", "nu", "W", "r", "R", "rod_mass", "rod_radius", "disk_inertia", "gamma", "Omega")
#: Valid values of each keyword (ranges the paper and the docs use, a little wider).
VALID = {
    "torque": st.sampled_from(["none", "energy", "self"]),
    "mu": st.floats(-0.5, 1.0),
    "nu": st.floats(0.0, 3.0),
    "W": st.floats(0.01, 3.0),
    "r": st.floats(0.01, 0.99),
    "R": st.floats(0.5, 2.0),
    "rod_mass": st.floats(1e-3, 1.0),
    "rod_radius": st.floats(0.001, 0.05),
    "disk_inertia": st.floats(0.1, 3.0),
    "gamma": st.floats(0.0, 1.0),
    "Omega": st.floats(1.0, 60.0),
    "regularizer": st.sampled_from(["mujoco", "calibrated"]),
    "project": st.booleans(),
    "drift_tol": st.floats(1e-12, 1e-6),
    "on_drift": st.sampled_from(["raise", "warn"]),
    "input_tol": st.floats(1e-9, 1e-4),
}
REDUCED_OPTIONS = ("project", "drift_tol", "on_drift", "input_tol")
#: Numbers of steps a valid draw takes (small: the property is about the checks, not long runs).
SMALL_N = 20
#: Step counts that must be refused at once (not run): not positive, not integers, beyond int64.
BAD_N = (0, -1, -(2**70), 2**63, 2**64, 10**30, 10**400, 1.5, 3.0, "3", None, NAN, float("inf"), [3],
         np.float64(2.0))
BUDGET = 20.0
ERRORS = (ValueError, TypeError)


@functools.cache
def built(name: str):
    """One system of each name with its defaults (kept across examples: they are not modified)."""
    return make_system(name)


@pytest.fixture(scope="module", autouse=True)
def _in_tmp_cwd(tmp_path_factory):
    """Run in a temporary folder: MuJoCo writes MUJOCO_LOG.TXT into the working folder when it warns."""
    old = os.getcwd()
    os.chdir(tmp_path_factory.mktemp("fuzz-api"))
    yield
    os.chdir(old)


@pytest.fixture(scope="module", autouse=True)
def _warm(_in_tmp_cwd):
    """Compile (or load) every kernel once, outside the examples' deadlines."""
    for name in SYSTEMS:
        s = built(name)
        x = s.initial_state(0)
        s.advance(x, 0.0, s.default_dt, 2)
    make_system("exact", r=0.5, R=1.2).initial_state(1)
    geo.place(geo.surface_point(0, 0.3, 1.0), 0.3, 1.0)
    geo.critical_values(0.3, n_random=2)


def params_for(name: str):
    """Keyword dicts for ``make_system(name, ...)``: mostly keywords that apply, valid or not."""
    own = APPLIES[name]
    others = tuple(k for k in COMMON if k not in own)
    opts = REDUCED_OPTIONS if name != "twin" else ()
    keys = st.one_of(st.lists(st.sampled_from(own), max_size=len(own), unique=True),
                     st.lists(st.sampled_from(own + others + opts + ("bogus",)), max_size=4, unique=True))

    @st.composite
    def draw(draw_):
        out = {}
        for k in draw_(keys):
            valid = VALID.get(k, st.floats(0.0, 1.0))
            out[k] = draw_(st.one_of(valid, valid, anything(valid)))
        return out

    return draw()


def _names(params, *extra):
    return [*params, *extra]


def check_refusal_message(exc: BaseException, names) -> None:
    assert names_one_of(str(exc), names), f"{type(exc).__name__} does not name one of {names}: {exc}"


def check_build_and_step(name: str, params: dict, seed: int = 0) -> None:
    """make_system, initial_state, advance 3 steps, observe: refused cleanly or finite."""
    with time_budget(BUDGET, f"make_system({name!r}, **{params!r})"):
        try:
            s = make_system(name, **params)
        except ERRORS as exc:
            check_refusal_message(exc, _names(params, "system", "torque"))
            return
        assert isinstance(s.params, dict)
        assert all(is_finite_array(v) for v in s.params.values() if isinstance(v, (int, float))), s.params
        dt = s.default_dt
        assert isinstance(dt, float) and math.isfinite(dt) and dt > 0, f"default_dt = {dt!r}"
        try:
            x = s.initial_state(seed)
        except ValueError as exc:  # e.g. lengths that assemble but have no regular surface point
            check_refusal_message(exc, _names(params))
            return
        x = np.asarray(x)
        assert x.shape == (s.dim,) and is_finite_array(x), f"initial_state: {x!r}"
        try:
            y = s.advance(x, 0.0, dt, 3)
        except ValueError as exc:  # a parameter for which the default step blows up
            check_refusal_message(exc, _names(params, "dt"))
            return
        y = np.asarray(y)
        assert y.shape == (s.dim,) and is_finite_array(y), f"advance: {y!r}"
        obs = s.observe(y)
        assert all(is_finite_array(v) for v in obs.values()), obs


@examples(120)
@given(name=st.sampled_from(REDUCED), data=st.data())
def test_make_system_reduced(name, data):
    check_build_and_step(name, data.draw(params_for(name), label="params"))


@examples(8)
@given(params=params_for("twin"))
def test_make_system_twin(params):
    check_build_and_step("twin", params)


@examples(30)
@given(name=st.one_of(st.sampled_from(SYSTEMS), wrong_type(), st.text(max_size=12)),
       params=st.dictionaries(st.sampled_from((*COMMON, "bogus", "dt")),
                              anything(st.floats(0.0, 1.0)), max_size=3))
def test_make_system_names(name, params):
    """Unknown names, names of the wrong type, keywords that do not apply."""
    if name == "twin":
        params = {k: v for k, v in params.items() if k not in ("dt",)}
    with time_budget(BUDGET, f"make_system({name!r})"):
        try:
            s = make_system(name, **params)
        except ERRORS as exc:
            check_refusal_message(exc, _names(params, "system", "torque"))
            return
    assert s.dim >= 6


# --------------------------------------------------------------------------- advance


def states(name: str):
    """X for advance: valid states, wrong shapes, non-finite entries, wrong types, off the surface."""
    s = built(name)
    valid = st.integers(0, 3).map(lambda k: s.initial_state(k))

    def poison(args):
        x, i, v = args
        x = x.copy()
        x[i % x.size] = v
        return x

    return st.one_of(
        valid, valid, valid,
        st.tuples(valid, st.integers(0, 11), bad_number()).map(poison),
        st.sampled_from([0, 1, 3, 5, 7, 8, 12]).filter(lambda k: k != s.dim).map(np.ones),
        st.tuples(valid, st.floats(1e-5, 1e-1)).map(lambda a: a[0] + a[1]),  # off the constraint
        st.lists(st.floats(-10, 10), min_size=s.dim, max_size=s.dim),
        wrong_type(),
        valid.map(lambda x: [list(x)]),
        valid.map(lambda x: x.astype(np.float32)),
    )


def steps_dt(name: str):
    if name == "twin":
        ts = built("twin").timestep
        return st.integers(1, 3).map(lambda k: k * ts)
    return st.floats(1e-4, 0.05)


def check_advance(name, x, t, dt, n):
    s = built(name)
    with time_budget(BUDGET, f"{name}.advance(x, {t!r}, {dt!r}, {n!r})"):
        try:
            y = s.advance(x, t, dt, n)
        except ERRORS as exc:
            check_refusal_message(exc, ["x", "t", "dt", "nsteps", "state", *s.params])
            return
    y = np.asarray(y)
    assert y.shape == (s.dim,) and is_finite_array(y), f"advance returned {y!r}"


def advance_args(name: str, n_max: int):
    return dict(
        x=states(name),
        t=st.one_of(st.floats(-100.0, 100.0), st.just(0.0), bad_number(), wrong_type()),
        dt=st.one_of(steps_dt(name), steps_dt(name), bad_number(), wrong_type(),
                     st.sampled_from([1e30, 0.0123456] if name == "twin" else [1e6, 1e30, 0.0123456])),
        n=st.one_of(st.integers(1, n_max), st.integers(1, n_max).map(np.int64), st.sampled_from(BAD_N)),
    )


@examples(150)
@given(data=st.data(), name=st.sampled_from(REDUCED))
def test_advance_reduced(data, name):
    kw = {k: data.draw(v, label=k) for k, v in advance_args(name, SMALL_N).items()}
    check_advance(name, **kw)


@examples(15)
@given(**advance_args("twin", 5))
def test_advance_twin(x, t, dt, n):
    check_advance("twin", x, t, dt, n)


@pytest.mark.parametrize("name", WITH_SPICE)
@pytest.mark.parametrize("n", [2**63, 10**30, 10**400])
def test_huge_step_count_refused_fast(name, n):
    """A step count beyond int64 is refused at once, naming nsteps.

    It used to wrap to 0 steps, or fail in numba's typing.
    """
    s = built(name)
    x = s.initial_state(0)
    with time_budget(5.0, f"{name}.advance(n={n})"), pytest.raises(ValueError, match="nsteps"):
        s.advance(x, 0.0, s.default_dt, n)


def test_twin_huge_dt_refused_fast():
    """Dt = 1e300 is 1e303 engine timesteps: refused at once, naming dt (it used to run forever)."""
    s = built("twin")
    with time_budget(5.0, "twin.advance(dt=1e300)"), pytest.raises(ValueError, match="dt"):
        s.advance(s.initial_state(0), 0.0, 1e300, 1)


# --------------------------------------------------------------------------- found by this suite


@pytest.mark.parametrize("name", ["hinge", "circuit", "twin"])
@pytest.mark.parametrize("t", [float("nan"), float("inf"), "0", None])
def test_time_must_be_finite(name, t):
    """T is checked like dt and nsteps.

    It reached the kernels: NaN then blamed dt, '0' gave float()'s message.
    """
    s = built(name)
    with pytest.raises(ERRORS, match=r"\bt\b"):
        s.advance(s.initial_state(0), t, s.default_dt, 1)


@pytest.mark.parametrize("name", ["hinge", "circuit", "exact", "twin"])
@pytest.mark.parametrize("seed", [-1, 1.5, "3", True])
def test_initial_state_seed_named(name, seed):
    with pytest.raises(ERRORS, match="seed"):
        built(name).initial_state(seed)


@pytest.mark.parametrize("name", ["geodesic", "twin"])
@pytest.mark.parametrize("W", [1e300, 1e20, 1e-310])
def test_kinetic_energy_range(name, W):
    """An extreme W is refused, naming W.

    W beyond 1e12 made initial_state's own state fail advance's input check ('x is off the
    constraint'), below ~1e-309 an infinite default step ('dt must be ...').
    """
    kw = {"torque": "none"} if name == "twin" else {}
    with pytest.raises(ValueError, match="W"):
        make_system(name, W=W, **kw)


@pytest.mark.parametrize(("kw", "word"), [({"cache_size": "a"}, "cache_size"), ({"ledger_size": [1]}, "ledger_size"),
                                          ({"regularizer": [0.1]}, "regularizer"), ({"fd_eps": True}, "fd_eps"),
                                          ({"torque": "none", "W": "a"}, "W"),
                                          # MuJoCo's "mass and inertia of moving bodies must be larger
                                          # than mjMINVAL ... 'rod1'": TwinParams checks only > 0
                                          ({"rod_mass": 1e-300}, "rod_mass")])
def test_twin_options_named(kw, word):
    with pytest.raises(ERRORS, match=word):
        make_system("twin", **kw)


def test_geometry_edge_cases():
    assert geo.coincidence_threshold(geo.R_COINCIDE) > 0  # r * r rounded below 3/4: math domain error
    with pytest.raises(ValueError, match="too small"):
        geo.check_assembly(1e-300, 1.0)  # "valid: 1 - r = 1 < R < 1"
    with pytest.raises(ValueError, match="keep"):
        geo.place(np.array([0.3, 0.2, 0.1]), 0.2, 1.0, keep=(0.5, 1))  # silently int(0.5) = 0
    th = geo.surface_point(0, 0.2, 1.0)
    with pytest.raises(ValueError, match="omega"):
        geo.project_velocity(th, [1.7e308, -1.7e308, 1.0], 0.2, 1.0)  # returned inf/nan
    with pytest.raises(ERRORS, match="n_random"):
        geo.critical_values(0.3, n_random=-1)  # numpy's "negative dimensions"
    with pytest.raises(ERRORS, match="r_values"):
        geo.valid_range("a")


# --------------------------------------------------------------------------- geometry


def lengths_r():
    return st.one_of(st.floats(0.01, 0.99), st.floats(0.01, 0.99), st.sampled_from([0.5, 0.75, 0.8660254037844386]),
                     bad_number(), wrong_type(), st.sampled_from([1.0, 2.0]))


def lengths_R():
    return st.one_of(st.floats(0.5, 2.0), st.floats(0.85, 1.15), bad_number(), wrong_type(),
                     st.sampled_from([0.9, 1.1, 1.5, 100.0]))


def thetas(batch: bool):
    one = st.lists(st.floats(-10.0, 10.0), min_size=3, max_size=3).map(np.array)
    special = st.sampled_from([np.zeros(3), np.full(3, math.pi), np.array([0.0, math.pi, 0.0]),
                               np.array([1e300, 0.0, 0.0]), np.array([1e20, -1e20, 3.0])])
    bad = st.one_of(
        st.tuples(one, st.integers(0, 2), bad_number()).map(lambda a: np.where(np.arange(3) == a[1], a[2], a[0])),
        st.sampled_from([np.zeros(2), np.zeros(4), np.zeros((2, 2)), np.zeros(0)]),
        wrong_type(),
    )
    opts = [one, one, one, special, bad]
    if batch:
        opts.append(st.integers(0, 4).flatmap(
            lambda k: st.lists(st.floats(-10.0, 10.0), min_size=3 * k, max_size=3 * k)
            .map(lambda v, k=k: np.array(v).reshape(k, 3))))
    return st.one_of(*opts)


def _finite_or_documented(out, r) -> bool:
    """Finite, or infinite where documented (the circumradius of collinear pins, r >= 3/4)."""
    if is_finite_array(out):
        return True
    rv = float(r)
    return rv >= geo.R_COLLINEAR and not np.any(np.isnan(np.asarray(out, dtype=float)))


GEO_NAMES = ["theta", "r", "R", "omega", "keep", "seed", "seed_or_rng", "n_random", "r_values", "tol"]


def _geo_call(fn, *args, **kw):
    with time_budget(BUDGET, f"{fn.__name__}{args!r}"):
        try:
            return True, fn(*args, **kw)
        except ERRORS as exc:
            check_refusal_message(exc, GEO_NAMES)
            return False, None


@pytest.mark.filterwarnings("error::RuntimeWarning")  # a warning would reach the CLI's stderr
@examples(80)
@given(theta=thetas(batch=True), r=lengths_r(), R=lengths_R())
def test_geometry_closure_family(theta, r, R):
    ok, F = _geo_call(geo.closure, theta, r, R)
    if ok:
        t = np.asarray(theta, dtype=float)
        assert np.shape(F) == t.shape[:-1] and _finite_or_documented(F, r), F
    ok, g = _geo_call(geo.closure_grad, theta, r, R)
    if ok:
        assert np.shape(g) == np.shape(theta)
    ok, H = _geo_call(geo.closure_hess, theta, r, R)
    if ok:
        assert np.shape(H) == (*np.shape(theta), 3)
    ok, rho = _geo_call(geo.circumradius, theta, r)
    if ok:
        assert np.shape(rho) == np.shape(theta)[:-1] and _finite_or_documented(rho, r)
    ok, P = _geo_call(geo.pins, theta, r)
    if ok:
        assert np.shape(P) == (*np.shape(theta)[:-1], 3, 2) and is_finite_array(P)
    ok, centre = _geo_call(geo.circumcentre, theta, r)
    if ok:
        assert np.shape(centre) == (*np.shape(theta)[:-1], 2)


def _check_placement(pl, r, R):
    assert pl.theta.shape == (3,) and pl.pins.shape == (3, 2) and pl.P0.shape == (2,)
    assert pl.rod_angles.shape == (3,)
    for v in (pl.theta, pl.pins, pl.P0, pl.rod_angles, pl.residual):
        assert is_finite_array(v), pl
    assert pl.residual <= 1e-10 * max(1.0, float(R)), pl


@pytest.mark.filterwarnings("error::RuntimeWarning")  # a warning would reach the CLI's stderr
@examples(80)
@given(theta=thetas(batch=False), r=lengths_r(), R=lengths_R(),
       keep=st.one_of(st.none(), st.none(), st.sampled_from([(0, 1), (1, 2), (0, 2)]),
                      st.sampled_from([(0, 0), (0, 3), (0.5, 1), "ab", 1, (0, 1, 2), (True, 1)])),
       omega=st.one_of(st.lists(st.floats(-5.0, 5.0), min_size=3, max_size=3),
                       st.sampled_from([[1e300, 1e300, 0.0], [1.7e308, -1.7e308, 1.0], [NAN, 0, 0], [1, 2]]),
                       wrong_type()))
def test_geometry_place(theta, r, R, keep, omega):
    ok, pl = _geo_call(geo.place, theta, r, R, keep=keep)
    if not ok:
        return
    _check_placement(pl, r, R)
    ok, w = _geo_call(geo.project_velocity, pl.theta, omega, r, R)
    if ok:
        assert w.shape == (3,) and is_finite_array(w), w
    ok, rates = _geo_call(geo.placement_rates, pl.theta, omega, r, R)
    if ok:
        wt, rr, p0 = rates
        assert wt.shape == (3,) and rr.shape == (3,) and p0.shape == (2,)
        assert all(is_finite_array(a) for a in rates), rates


@pytest.mark.filterwarnings("error::RuntimeWarning")  # a warning would reach the CLI's stderr
@examples(60)
@given(r=lengths_r(), R=lengths_R(),
       seed=st.one_of(st.integers(0, 2**64), st.sampled_from([-1, 1.5, "3", None, True, NAN])))
def test_geometry_lengths_and_surface(r, R, seed):
    ok, lr = _geo_call(geo.check_lengths, r, R)
    if ok:
        assert all(isinstance(v, float) and math.isfinite(v) for v in lr)
    ok, ar = _geo_call(geo.assembly_range, r)
    if ok:
        lo, hi = ar
        assert math.isfinite(lo) and (math.isfinite(hi) or float(r) >= geo.R_COLLINEAR) and lo <= hi
    ok, _ = _geo_call(geo.check_assembly, r, R)
    ok2, th = _geo_call(geo.surface_point, seed, r, R)
    if ok2:
        assert ok, "surface_point succeeded where check_assembly refuses"
        assert th.shape == (3,) and is_finite_array(th)
        assert abs(geo.closure(th, r, R)) <= 1e-10 * max(1.0, float(R))
    ok, c = _geo_call(geo.coincidence_threshold, r)
    if ok:
        assert isinstance(c, float) and not math.isnan(c)
    ok, cf = _geo_call(geo.critical_values_closed_form, r)
    if ok:
        assert all(is_finite_array(v) for v in cf.values()), cf


@pytest.mark.filterwarnings("error::RuntimeWarning")  # a warning would reach the CLI's stderr
@examples(25)
@given(r=lengths_r(),
       n_random=st.one_of(st.integers(0, 4), st.sampled_from([-1, 10**12, 2.5, "4", None])),
       seed=st.one_of(st.integers(0, 3), st.sampled_from([-1, 0.5, "0"])))
def test_geometry_critical_values(r, n_random, seed):
    ok, cv = _geo_call(geo.critical_values, r, n_random=n_random, seed=seed)
    if ok:
        for d in cv:
            assert math.isfinite(d["value"]) and isinstance(d["index"], int)
            assert d["theta"].ndim == 2 and d["theta"].shape[1] == 3 and is_finite_array(d["theta"])


@pytest.mark.filterwarnings("error::RuntimeWarning")  # a warning would reach the CLI's stderr
@examples(15)
@given(r_values=st.one_of(st.lists(st.floats(0.05, 0.95), min_size=1, max_size=2),
                          st.lists(st.sampled_from((*BAD_NUMBERS, 0.5)), min_size=1, max_size=2),
                          st.sampled_from(["a", [[0.1, 0.2]], [["a"]], [], None]),
                          st.sampled_from(WRONG_TYPES)))
def test_geometry_valid_range(r_values):
    if r_values is None:
        return  # None is the documented default (99 values, seconds): not a fuzz case
    ok, m = _geo_call(geo.valid_range, r_values, n_random=2)
    if ok:
        assert m.r.ndim == 1 and len(m.critical) == m.r.size
        assert is_finite_array(m.R_min)


# --------------------------------------------------------------------------- slow: many more examples


@pytest.mark.slow
@SLOW
@given(name=st.sampled_from(SYSTEMS), data=st.data())
def test_slow_make_system(name, data):
    check_build_and_step(name, data.draw(params_for(name), label="params"),
                         seed=data.draw(st.integers(0, 2**32), label="seed"))


@pytest.mark.slow
@SLOW
@given(data=st.data(), name=st.sampled_from(SYSTEMS))
def test_slow_advance(data, name):
    kw = {k: data.draw(v, label=k) for k, v in advance_args(name, 5 if name == "twin" else 200).items()}
    check_advance(name, **kw)


@pytest.mark.filterwarnings("error::RuntimeWarning")  # a warning would reach the CLI's stderr
@pytest.mark.slow
@SLOW
@given(theta=thetas(batch=False), r=lengths_r(), R=lengths_R(),
       keep=st.sampled_from([None, (0, 1), (1, 2), (0, 2)]),
       omega=st.lists(st.floats(-1e3, 1e3), min_size=3, max_size=3))
def test_slow_geometry_place(theta, r, R, keep, omega):
    test_geometry_place.hypothesis.inner_test(theta, r, R, keep, omega)
