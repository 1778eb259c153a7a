"""Tests of the closure geometry (linkage.geometry): F, derivatives, expansion (12), placement, range."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from linkage import geometry as G

TWO_PI = 2.0 * math.pi
LENGTHS = [(0.05, 1.0), (0.2, 0.9), (0.3, 1.1), (0.5, 1.0), (0.6, 1.4), (0.7, 0.6), (0.8, 1.0)]


def rho_raw(theta, r):
    """Circumradius by the paper's formula R = abc / 4S (no checks; any real r)."""
    P = G._pins(np.asarray(theta, float), r)
    a = np.linalg.norm(P[..., 1, :] - P[..., 2, :], axis=-1)
    b = np.linalg.norm(P[..., 2, :] - P[..., 0, :], axis=-1)
    c = np.linalg.norm(P[..., 0, :] - P[..., 1, :], axis=-1)
    u = P[..., 1, :] - P[..., 0, :]
    v = P[..., 2, :] - P[..., 0, :]
    S = 0.5 * np.abs(u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0])
    return a * b * c / (4.0 * S)


def eq11(theta, r, R):
    """Left side of eq. (11), [(abc)^2 / 4R^2 - (b x c)^2], from the pin coordinates (10).

    The pin coordinates are taken with erratum 1. A polynomial in r, so r may be complex
    (complex-step derivative).
    """
    t = np.asarray(theta, float)
    c = np.exp(2j * np.pi * np.arange(3) / 3)
    ce = c * np.exp(1j * t)
    x = c.real - r * ce.real
    y = c.imag - r * ce.imag
    s12 = (x[0] - x[1]) ** 2 + (y[0] - y[1]) ** 2
    s23 = (x[1] - x[2]) ** 2 + (y[1] - y[2]) ** 2
    s31 = (x[2] - x[0]) ** 2 + (y[2] - y[0]) ** 2
    cross = x[1] * y[2] + x[2] * y[0] + x[0] * y[1] - x[2] * y[1] - x[0] * y[2] - x[1] * y[0]
    return s12 * s23 * s31 / (4.0 * R * R) - cross**2


def random_thetas(n, seed):
    return np.random.default_rng(seed).uniform(-np.pi, np.pi, (n, 3))


# --------------------------------------------------------------------------- conventions


def test_centres_and_pins_follow_erratum_1():
    c = np.exp(2j * np.pi * np.arange(3) / 3)
    assert np.allclose(G.CENTRES, np.stack([c.real, c.imag], -1), atol=1e-15)
    t = np.array([0.3, -1.1, 2.5])
    z = c * (1 - 0.25 * np.exp(1j * t))
    assert np.allclose(G.pins(t, 0.25), np.stack([z.real, z.imag], -1), atol=1e-15)
    # vectorised over leading dims
    T = random_thetas(12, 0).reshape(3, 4, 3)
    assert G.pins(T, 0.3).shape == (3, 4, 3, 2)
    assert G.circumradius(T, 0.3).shape == (3, 4)
    assert G.circumcentre(T, 0.3).shape == (3, 4, 2)
    assert G.closure_grad(T, 0.3, 1.0).shape == (3, 4, 3)
    assert G.closure_hess(T, 0.3, 1.0).shape == (3, 4, 3, 3)


@pytest.mark.parametrize("r", [0.1, 0.5, 0.8])
def test_circumradius_is_paper_formula_and_centre_equidistant(r):
    T = random_thetas(200, 1)
    rho = G.circumradius(T, r)
    assert np.allclose(rho, rho_raw(T, r), rtol=1e-10)
    centre = G.circumcentre(T, r)
    d = np.linalg.norm(G.pins(T, r) - centre[:, None, :], axis=-1)
    assert np.allclose(d, rho[:, None], rtol=1e-10)
    # eq. (11) = 4 S^2 (rho^2 / R^2 - 1): F = 0 and eq. (11) = 0 are the same surface
    for t, rh in zip(T[:20], rho[:20]):
        P = G.pins(t, r)
        u, v = P[1] - P[0], P[2] - P[0]
        S2 = (0.5 * (u[0] * v[1] - u[1] * v[0])) ** 2
        assert eq11(t, r, 1.3).real == pytest.approx(4 * S2 * (rh**2 / 1.3**2 - 1), rel=1e-9, abs=1e-13)


def test_radius_bounds_proved_in_docs():
    # rho >= 1 - r always (the circle of radius rho + r around O encloses the centres);
    # for r < 3/4, rho <= assembly_range's R_max
    for r in (0.1, 0.45, 0.55, 0.7):
        rho = G.circumradius(random_thetas(20000, 2), r)
        lo, hi = G.assembly_range(r)
        assert rho.min() >= lo - 1e-12 and rho.max() <= hi + 1e-12
        assert rho.min() < lo + 0.02 and rho.max() > hi - 0.05 * (hi - 1)
    assert G.assembly_range(0.8)[1] == math.inf
    # attained: theta = 0 gives 1 - r, theta = pi gives 1 + r
    assert G.circumradius(np.zeros(3), 0.3) == pytest.approx(0.7, abs=1e-15)
    assert G.circumradius(np.full(3, np.pi), 0.3) == pytest.approx(1.3, abs=1e-15)


# --------------------------------------------------------------------------- derivatives


def fd_grad_hess(f, t, h):
    """Central finite differences of a scalar f at t, Richardson-extrapolated (error O(h^4))."""
    E = np.eye(3)

    def once(h):
        g = np.array([(f(t + h * e) - f(t - h * e)) / (2 * h) for e in E])
        H = np.empty((3, 3))
        for i in range(3):
            for j in range(3):
                a, b = h * E[i], h * E[j]
                H[i, j] = (f(t + a + b) - f(t + a - b) - f(t - a + b) + f(t - a - b)) / (4 * h * h)
        return g, H

    g1, H1 = once(h)
    g2, H2 = once(h / 2)
    return (4 * g2 - g1) / 3, (4 * H2 - H1) / 3


@pytest.mark.parametrize("r,R", LENGTHS)
def test_gradient_and_hessian_match_finite_differences(r, R):
    for t in random_thetas(6, int(100 * r)):
        g = G.closure_grad(t, r, R)
        H = G.closure_hess(t, r, R)
        gfd, _ = fd_grad_hess(lambda x: G.closure(x, r, R), t, 1e-4)
        # smaller steps where the pins are nearly collinear (r = 0.8: rho and its derivatives large)
        h = 1e-3 / max(1.0, G.circumradius(t, r)) ** 0.6
        _, Hfd = fd_grad_hess(lambda x: G.closure(x, r, R), t, h)
        scale = 1.0 + np.abs(H).max()
        assert np.abs(g - gfd).max() < 1e-9 * scale
        assert np.abs(H - Hfd).max() < 1e-6 * scale
        assert np.allclose(H, H.T, atol=1e-14 * scale)


@pytest.mark.parametrize("r,R", LENGTHS)
def test_numba_kernel_matches_numpy_reference(r, R):
    T = random_thetas(300, 7)
    F = G.closure(T, r, R)
    g = G.closure_grad(T, r, R)
    H = G.closure_hess(T, r, R)
    gi = np.empty(3)
    Hi = np.empty((3, 3))
    for k, t in enumerate(T):
        Fn, gn, Hn = G.closure_derivs_nb(t, r, R)
        scale = 1.0 + np.abs(H[k]).max()
        assert Fn == pytest.approx(F[k], abs=1e-12 * scale)
        assert np.abs(gn - g[k]).max() < 1e-12 * scale
        assert np.abs(Hn - H[k]).max() < 1e-11 * scale
        Fi = G.closure_derivs_into_nb(t, r, R, gi, Hi)
        assert Fi == Fn and np.array_equal(gi, gn) and np.array_equal(Hi, Hn)


def test_numba_kernel_is_callable_from_njit():
    import numba

    @numba.njit
    def total(thetas, r, R):
        s = 0.0
        for k in range(thetas.shape[0]):
            F, g, H = G.closure_derivs_nb(thetas[k], r, R)
            s += F + g.sum() + H.sum()
        return s

    T = random_thetas(50, 3)
    ref = sum(G.closure(t, 0.3, 1.0) + G.closure_grad(t, 0.3, 1.0).sum() + G.closure_hess(t, 0.3, 1.0).sum()
              for t in T)
    assert total(T, 0.3, 1.0) == pytest.approx(ref, rel=1e-10)


# --------------------------------------------------------------------------- expansion (12), limits


@pytest.mark.parametrize("R", [0.8, 1.0, 1.3])
def test_first_order_expansion_dF_dr_at_r0(R):
    # F = rho - R and rho(theta; 0) = 1, so dF/dr|_{r=0} = -(sum cos theta)/3 for every R
    # (central difference in r through r = 0; F is smooth in r there, error O(h^2))
    h = 1e-5
    for t in random_thetas(20, 4):
        d = (rho_raw(t, h) - rho_raw(t, -h)) / (2 * h)
        assert d == pytest.approx(-np.cos(t).sum() / 3, abs=1e-9)
        F0 = G._circum(G._pins(t, 0.0))[1] - R
        assert F0 == pytest.approx(1.0 - R, abs=1e-15)


@pytest.mark.parametrize("R", [0.7, 1.0, 1.2, 1.5])
def test_expansion_12_of_the_squared_form_11(R):
    # (12) is -4 R^2 times eq. (11) to first order in r: exact at r = 0 and in d/dr at r = 0
    # (complex-step derivative: eq. (11) is a polynomial in r, so this is exact to rounding)
    eps = 1e-30
    for t in random_thetas(20, 5):
        S = np.cos(t).sum()
        E0 = -4 * R * R * eq11(t, 0.0, R)
        assert E0 == pytest.approx(27 * (R * R - 1), abs=1e-12)
        dE = -4 * R * R * (eq11(t, 1j * eps, R).imag / eps)
        assert dE == pytest.approx(-18 * (2 * R * R - 3) * S, abs=1e-11)
        # and the remainder is second order: |E(r) - (12)| / r^2 stays bounded as r -> 0
        rem = [abs(-4 * R * R * eq11(t, r, R).real - (27 * (R * R - 1) - 18 * r * (2 * R * R - 3) * S)) / r**2
               for r in (1e-2, 1e-3)]
        assert rem[1] < 1.5 * rem[0] + 1e-6


def test_schwarz_limit_R1_small_r():
    # R = 1: F / r -> -(sum cos theta)/3 with an O(r) error (ratio ~ 10 per decade)
    T = random_thetas(30, 6)
    errs = [np.abs(G.closure(T, r, 1.0) / r + np.cos(T).sum(-1) / 3).max() for r in (1e-2, 1e-3, 1e-4)]
    assert errs[0] < 0.1
    assert 5 < errs[0] / errs[1] < 20 and 5 < errs[1] / errs[2] < 20
    # placed points at R = 1 lie on sum cos theta = 0 up to O(r)
    for r in (1e-2, 1e-3):
        S = [np.cos(G.surface_point(s, r, 1.0)).sum() for s in range(10)]
        assert np.abs(S).max() < 10 * r


def test_general_R_surface_from_12_at_small_r():
    # R = 1 + kappa r: the exact surface has sum cos theta -> -3 kappa as r -> 0, which is also
    # (12) solved for sum cos theta, 27 (R^2 - 1) / (18 r (2 R^2 - 3)) -> -3 kappa
    kappa = 0.5
    for r in (1e-3, 1e-4):
        R = 1 + kappa * r
        pred12 = 27 * (R * R - 1) / (18 * r * (2 * R * R - 3))
        for s in range(5):
            S = np.cos(G.surface_point(s, r, R)).sum()
            assert S == pytest.approx(-3 * kappa, abs=20 * r)
            assert S == pytest.approx(pred12, abs=20 * r)


@pytest.mark.parametrize("r", [0.05, 0.3, 0.6, 0.9])
def test_uniform_rotation_is_a_rigid_translation(r):
    for phi in np.random.default_rng(8).uniform(-np.pi, np.pi, 10):
        t = phi - TWO_PI * np.arange(3) / 3
        P = G.pins(t, r)
        assert np.allclose(P - G.CENTRES, -r * np.array([np.cos(phi), np.sin(phi)]), atol=1e-15)
        assert abs(G.closure(t, r, 1.0)) < 1e-14
        pl = G.place(t, r, 1.0)
        assert np.allclose(pl.theta, t, atol=1e-14)
        assert np.allclose(pl.P0, -r * np.array([np.cos(phi), np.sin(phi)]), atol=1e-14)
        # moving along it (omega = (1, 1, 1)) is tangent; rods translate without turning
        w, rates, p0dot = G.placement_rates(t, np.ones(3), r, 1.0)
        assert np.allclose(w, 1.0, atol=1e-12)
        assert np.allclose(rates, 0.0, atol=1e-12)
        assert np.allclose(p0dot, r * np.array([np.sin(phi), -np.cos(phi)]), atol=1e-12)


# --------------------------------------------------------------------------- placement


@pytest.mark.parametrize("r,R", LENGTHS)
def test_place_lands_on_surface(r, R):
    rng = np.random.default_rng(9)
    for s in range(8):
        t = G.surface_point(s, r, R) + 0.05 * rng.standard_normal(3)
        pl = G.place(t, r, R)
        assert pl.residual <= 1e-13 * max(1, R)
        assert abs(G.closure(pl.theta, r, R)) <= 1e-13 * max(1, R)
        assert np.allclose(np.linalg.norm(pl.pins - pl.P0, axis=-1), R, atol=1e-12 * max(1, R))
        assert np.abs(pl.theta - t).max() < 0.5  # a nearby point, not some far one
        v = pl.P0 - pl.pins
        assert np.allclose(pl.rod_angles, np.arctan2(v[:, 1], v[:, 0]))
        assert pl.r == r and pl.R == R
        for keep in ((0, 1), (1, 2), (0, 2)):
            tin = pl.theta.copy()
            tin[3 - sum(keep)] += 0.02  # the solved angle starts off the surface
            pk = G.place(tin, r, R, keep=keep)
            assert pk.residual <= 1e-13 * max(1, R)
            assert np.allclose(np.linalg.norm(pk.pins - pk.P0, axis=-1), R, atol=1e-12 * max(1, R))
            kept = list(keep)
            assert np.array_equal(pk.theta[kept], tin[kept])  # bit for bit
            assert np.abs(pk.theta - tin).max() < 0.5


def test_place_everywhere_in_the_assembly_range():
    # every (r, R) strictly inside the assembly range (off the singular values) gets a point
    for r in (0.05, 0.25, 0.45, 0.55, 0.7, 0.8, 0.86):
        lo, hi = G.assembly_range(r)
        crit = [d["value"] for d in G.critical_values(r)]
        top = min(hi, 4.0)
        for R in np.linspace(lo, top, 9)[1:-1]:
            if min(abs(R - c) for c in crit) < 1e-6:
                continue
            pl = G.place(G.surface_point(3, r, R), r, R)
            assert pl.residual <= 1e-13 * max(1, R)
            assert np.allclose(np.linalg.norm(pl.pins - pl.P0, axis=-1), R, atol=1e-12 * max(1, R))


def test_project_velocity_is_tangent_and_idempotent():
    rng = np.random.default_rng(10)
    for r, R in LENGTHS:
        t = G.surface_point(1, r, R)
        w = rng.standard_normal(3)
        wt = G.project_velocity(t, w, r, R)
        g = G.closure_grad(t, r, R)
        assert abs(g @ wt) < 1e-14 * np.linalg.norm(g) * np.linalg.norm(w)
        assert np.allclose(G.project_velocity(t, wt, r, R), wt, atol=1e-15)
        assert np.linalg.norm(np.cross(w - wt, g)) < 1e-14 * np.linalg.norm(w)


@pytest.mark.parametrize("r,R", LENGTHS)
def test_placement_rates_match_finite_differences_of_place(r, R):
    rng = np.random.default_rng(11)
    h = 1e-5
    for s in range(4):
        t = G.surface_point(s, r, R)
        wt, rates, p0dot = G.placement_rates(t, rng.standard_normal(3), r, R)
        plus = G.place(t + h * wt, r, R)
        minus = G.place(t - h * wt, r, R)
        assert np.allclose((plus.theta - minus.theta) / (2 * h), wt, atol=1e-6)
        dang = np.mod(plus.rod_angles - minus.rod_angles + np.pi, TWO_PI) - np.pi
        assert np.allclose(dang / (2 * h), rates, atol=1e-6 * (1 + np.abs(rates).max()))
        assert np.allclose((plus.P0 - minus.P0) / (2 * h), p0dot, atol=1e-6 * (1 + np.abs(p0dot).max()))


# --------------------------------------------------------------------------- critical values, range


@pytest.mark.parametrize("r", [0.1, 0.4, 0.6, 0.8])
def test_critical_values_newton_equal_closed_forms(r):
    found = sorted({round(d["value"], 9) for d in G.critical_values(r)})
    closed = sorted({round(v, 9) for v in G.critical_values_closed_form(r).values()})
    assert found == closed
    for d in G.critical_values(r):  # they are critical points: grad F = 0
        for t in d["theta"]:
            assert np.abs(G.closure_grad(t, r, 1.0)).max() < 1e-11


def test_morse_count_small_r():
    # below r = (3 - sqrt 3)/4 the circumradius is a perfect Morse function on the 3-torus:
    # 1 minimum, 3 saddles of each index, 1 maximum (as sum cos theta)
    cv = G.critical_values(0.2)
    counts = {}
    for d in cv:
        counts[d["index"]] = counts.get(d["index"], 0) + len(d["theta"])
    assert counts == {0: 1, 1: 3, 2: 3, 3: 1}


def test_valid_range_band_contains_schwarz_surface():
    m = G.valid_range([0.05, 0.3, 0.5, 0.7, 0.9])
    for i, r in enumerate(m.r[:4]):
        cf = G.critical_values_closed_form(r)
        assert m.band_lo[i] == pytest.approx(cf["saddle"], abs=1e-9)
        assert m.band_hi[i] == pytest.approx(min(v for v in cf.values() if v > 1), abs=1e-9)
        assert m.band_lo[i] < 1 < m.band_hi[i] and m.smooth(i, 1.0)
        assert not m.smooth(i, cf["saddle"])
    assert math.isnan(m.band_lo[4])  # r = 0.9: pins can coincide on the R = 1 surface
    assert m.R_coincide[4] == pytest.approx(G.coincidence_threshold(0.9)) and m.R_coincide[4] < 1
    assert math.isinf(m.R_coincide[0])


def test_coincidence_threshold_is_attained():
    r = 0.9
    h = math.sqrt(r * r - 0.75)
    Q = -G.CENTRES[2] / 2 + h * G.CENTRES[2]  # where pins 1 and 2 can meet
    P = G.pins(np.zeros(3), r)
    th = []
    for k in (0, 1):
        w = complex(*(G.CENTRES[k] - Q)) * complex(G.CENTRES[k][0], -G.CENTRES[k][1]) / r
        assert abs(abs(w) - 1) < 1e-12
        th.append(math.atan2(w.imag, w.real))
    P = G.pins(np.array([th[0], th[1], 0.0]), r)
    assert np.allclose(P[0], P[1], atol=1e-12)
    assert np.linalg.norm(P[2] - Q) / 2 == pytest.approx(G.coincidence_threshold(r), abs=1e-12)


# --------------------------------------------------------------------------- bad input


@pytest.mark.parametrize("r,R,word", [
    (-0.1, 1.0, "r (pin radius)"), (0.0, 1.0, "r (pin radius)"), (1.0, 1.0, "r (pin radius)"),
    (1.5, 1.0, "r (pin radius)"), (math.nan, 1.0, "r (pin radius)"), (math.inf, 1.0, "r (pin radius)"),
    (0.2, -1.0, "R (rod length)"), (0.2, 0.0, "R (rod length)"), (0.2, math.nan, "R (rod length)"),
    (0.2, math.inf, "R (rod length)"),
])
def test_bad_lengths_raise_naming_the_parameter(r, R, word):
    with pytest.raises(ValueError, match=word.replace("(", r"\(").replace(")", r"\)")):
        G.check_lengths(r, R)
    for fn in (lambda: G.closure(np.zeros(3), r, R), lambda: G.place(np.ones(3), r, R),
               lambda: G.closure_grad(np.ones(3), r, R), lambda: G.project_velocity(np.ones(3), np.ones(3), r, R)):
        with pytest.raises(ValueError, match=r"pin radius|rod length"):
            fn()
    with pytest.raises(TypeError, match="r \\(pin radius\\)"):
        G.check_lengths("0.2", 1.0)


def test_bad_theta_raises():
    for bad in ([0.0, math.nan, 1.0], [math.inf, 0, 0]):
        with pytest.raises(ValueError, match="theta must be finite"):
            G.place(bad, 0.2, 1.0)
        with pytest.raises(ValueError, match="theta must be finite"):
            G.closure(bad, 0.2, 1.0)
    with pytest.raises(ValueError, match="theta must have shape"):
        G.place([0.0, 1.0], 0.2, 1.0)
    with pytest.raises(ValueError, match="omega must be finite"):
        G.project_velocity(np.ones(3), [0, math.nan, 0], 0.2, 1.0)


def test_impossible_lengths_raise_with_valid_range():
    with pytest.raises(ValueError, match=r"too short.*1 - r = 0\.8"):
        G.place(np.ones(3), 0.2, 0.75)
    with pytest.raises(ValueError, match=r"too long.*1\.2"):
        G.place(np.ones(3), 0.2, 1.25)
    with pytest.raises(ValueError, match=r"too long"):
        G.surface_point(0, 0.6, 2.1)  # R_max(0.6) = 2 (crank critical value)
    with pytest.raises(ValueError, match="single rigid configuration"):
        G.place(np.zeros(3), 0.2, 0.8)
    G.place(G.surface_point(0, 0.8, 50.0), 0.8, 50.0)  # r >= 3/4: long rods close (nearly collinear pins)


def test_unreachable_and_singular_theta_raise():
    # pins 1, 2 pushed outward are sqrt(3) (1 + r) = 2.25 apart: two rods of 0.75 cannot meet
    with pytest.raises(ValueError, match=r"theta.*2 R"):
        G.place(np.array([np.pi, np.pi, 0.0]), 0.3, 0.75, keep=(0, 1))
    # theta = 0 is a critical point of the circumradius (grad F = 0 exactly) off the R = 1 surface
    with pytest.raises(ValueError, match="no closed configuration reachable from theta"):
        G.place(np.zeros(3), 0.2, 1.0)
    with pytest.raises(ValueError, match="keep must name two distinct"):
        G.place(np.ones(3), 0.2, 1.0, keep=(0, 0))
    with pytest.raises(ValueError, match="singular"):
        G.project_velocity(np.zeros(3), np.ones(3), 0.2, 1.0)


# --------------------------------------------------------------------------- CLI


def test_cli_places_and_prints_one_json_object(capsys):
    from linkage.cli.main import main

    assert main(["geometry", "--r", "0.2", "--R", "1", "--theta", "0.3", "1.2", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["theta"][:2] == [0.3, 1.2]
    assert out["residual"] <= 1e-13
    assert np.allclose(out["rod_lengths"], 1.0, atol=1e-12)
    assert main(["geometry", "--r", "0.3", "--R", "1", "--omega", "1", "0", "0", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert abs(np.dot(out["grad_F"], out["omega"])) < 1e-14
    assert main(["geometry", "--r", "0.2", "--R", "0.5"]) == 2
    assert "too short" in capsys.readouterr().err


def test_cli_range_map_writes_figure(tmp_path, capsys):
    from linkage.cli.main import main

    png = tmp_path / "range.png"
    assert main(["geometry", "--range", "--n", "3", "--out", str(png), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert png.stat().st_size > 1000
    assert len(out["r"]) == 3 and out["R_max"][-1] is None  # r = 0.99: unbounded
