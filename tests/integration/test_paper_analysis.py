"""The paper's validations of the analysis tools on the project's own systems (reduced ODEs and the twin).

Fast checks run by default; the long studies (coexistence of chaos and the cycle, twin against ODE)
are marked slow. Numbers measured with these settings are listed in docs/analysis.md.
"""

import json
import math

import numpy as np
import pytest

import analysis

reduced = pytest.importorskip("linkage.reduced", reason="linkage.reduced (the reduced ODEs) is not there yet")
from linkage.reduced.rotation import chaotic_lifetime, rotating_frame_exponents  # noqa: E402
from linkage.registry import make_system  # noqa: E402

NU = 1.5
KAPPA = 0.70  # the paper's kappa (two digits)


def kappa_tolerance(stderr_l1, W):
    """Four standard errors of kappa = lambda1 / sqrt(W), plus the paper's rounding (0.70 is two digits).

    Four, not three: with 8 segments the error bar is itself uncertain (t-distribution, 7 degrees
    of freedom), and the seed-to-seed scatter at W = 1.2 was measured 1.7x the mean error bar.
    """
    return 4 * stderr_l1 / math.sqrt(W) + 0.006


@pytest.fixture(scope="module")
def geodesic_runs():
    out = {}
    for W in (0.3, 1.2):
        s = make_system("geodesic", W=W)
        out[W] = analysis.lyapunov_spectrum(s, dt=s.default_dt, T=800.0, nseg=8, seed=0)
    return out


def test_geodesic_flow_exponents_are_plus_minus_kappa_sqrt_W_at_two_energies(geodesic_runs):
    kappas = {}
    for W, r in geodesic_runs.items():
        l1, l2, l3, l4 = r.exponents
        assert r.physical and r.exponents.shape == (4,)
        kappas[W] = l1 / math.sqrt(W)
        assert abs(kappas[W] - KAPPA) < kappa_tolerance(r.stderr[0], W), (W, kappas[W], r.stderr)
        assert abs(l1 + l4) < 3 * math.hypot(r.stderr[0], r.stderr[3]) + 0.005  # conservative: +- pair
        assert abs(l2) < 0.02 and abs(l3) < 0.02                                 # along the flow, energy
    # no time scale: lambda ~ sqrt(W), the same kappa at both energies
    e = [4 * geodesic_runs[W].stderr[0] / math.sqrt(W) for W in (0.3, 1.2)]
    assert abs(kappas[0.3] - kappas[1.2]) < math.hypot(*e) + 0.005


def test_hinge_energy_law_exponents_kappa_sqrt_W_zero_minus_kappa_sqrt_W_minus_two_mu():
    mu = 0.12
    s = make_system("hinge", torque="energy", mu=mu, nu=NU)
    r = analysis.lyapunov_spectrum(s, dt=s.default_dt, T=1000.0, transient=200.0, nseg=8, seed=0)
    W = mu / (2 * NU)  # the attracting energy of W' = 2 (mu - 2 nu W) W
    l1, l2, l3, l4 = r.exponents
    assert abs(l1 / math.sqrt(W) - KAPPA) < kappa_tolerance(r.stderr[0], W)
    assert abs(l3 / math.sqrt(W) + KAPPA) < kappa_tolerance(r.stderr[2], W)
    assert abs(l2) < 3 * r.stderr[1] + 0.002
    assert l4 == pytest.approx(-2 * mu, abs=1e-6)  # the energy perturbation decays exactly at -2 mu


@pytest.fixture(scope="module")
def angles_at_039():
    out = {}
    for key, name, kw, T in (("potential", "potential", {}, 2000.0), ("hinge-self", "hinge", {"torque": "self"}, 500.0)):
        s = make_system(name, mu=0.39, nu=NU, **kw)
        out[key] = analysis.hyperbolicity_angles(s, dt=s.default_dt, T=T, transient=200.0, seed=0)
    return out


def test_potential_model_at_mu_039_has_angles_near_zero_the_hinge_model_does_not(angles_at_039):
    pot, hinge = angles_at_039["potential"], angles_at_039["hinge-self"]
    assert pot.physical and hinge.physical
    assert pot.stats["phi_min"] < 0.03 and pot.stats["phi_q001"] < 0.05  # tangencies: non-hyperbolic
    assert hinge.stats["phi_min"] > 0.3                                   # hyperbolic, away from 0
    assert hinge.stats["phi_q01"] > 10 * pot.stats["phi_q01"]
    for a in (pot, hinge):  # both vectors grow at the leading exponent: converged
        assert a.lambda1_adjoint == pytest.approx(a.lambda1_forward, rel=0.05)


def uniform_rotation_floquet(mu):
    s = make_system("potential", mu=mu, nu=NU)
    w = math.sqrt(mu / NU)
    x0 = np.array([0.0, -2 * math.pi / 3, -4 * math.pi / 3, w, w, w])
    return analysis.floquet_exponents(s, x0, 2 * math.pi / w, dt=0.005, wrap=(0, 1, 2))


def test_uniform_rotation_floquet_exponents_and_the_chaos_to_cycle_threshold():
    for mu in (0.3, 0.6):
        f = uniform_rotation_floquet(mu)
        assert f.orbit.converged
        assert f.orbit.T == pytest.approx(2 * math.pi / math.sqrt(mu / NU), rel=1e-9)
        np.testing.assert_allclose(np.sort(f.exponents)[::-1], rotating_frame_exponents(mu), atol=1e-6)
    assert uniform_rotation_floquet(0.3).leading > 0 and uniform_rotation_floquet(0.6).leading < 0
    mu_c = analysis.stability_threshold(lambda m: uniform_rotation_floquet(m).leading, 0.5, 0.6, xtol=1e-9)
    # closed form: the real co-rotating eigenvalue vanishes where 4 mu^2 + mu / nu = 3/2
    exact = (-1 / NU + math.sqrt(1 / NU**2 + 24)) / 8
    assert mu_c == pytest.approx(exact, abs=1e-7)
    assert round(mu_c, 4) == 0.5347  # the paper: "approximately at mu = 0.54"


def test_cli_lyapunov_and_angles_print_their_json_fields(capsys, tmp_path):
    from linkage.cli.main import main

    base = ["--system", "hinge", "--torque", "energy", "--mu", "0.12", "--nu", "1.5", "--T", "40",
            "--transient", "20", "--json", "--quiet"]
    assert main(["lyapunov", *base, "--nseg", "4", "--plot", str(tmp_path / "l.png")]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("exponents", "stderr", "physical", "T", "dt", "wall_s"):
        assert key in out
    assert out["physical"] is True and len(out["exponents"]) == 4 and len(out["stderr"]) == 4
    assert out["T"] == pytest.approx(40.0) and out["dt"] == pytest.approx(0.02)
    assert (tmp_path / "l.png").stat().st_size > 1000
    assert main(["lyapunov", *base, "--nseg", "4", "--full-space", "--k", "5"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["physical"] is False and len(out["exponents"]) == 5
    assert main(["angles", *base, "--plot", str(tmp_path / "a.png")]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("phi_min", "phi_q001", "phi_q01", "phi_median", "phi_mean", "n", "physical"):
        assert key in out
    assert out["physical"] is True and out["n"] == 200
    assert 0 <= out["phi_min"] <= out["phi_q001"] <= out["phi_q01"] <= out["phi_median"] <= math.pi / 2
    assert (tmp_path / "a.png").stat().st_size > 1000
    assert main(["angles", *base, "--full-space"]) == 0
    assert json.loads(capsys.readouterr().out)["physical"] is False
    assert main(["lyapunov", *base, "--dt", "-1"]) == 2


# ----------------------------------------------------------------------------- slow studies


@pytest.mark.slow
def test_chaos_below_the_threshold_transient_chaos_coexists_with_the_cycle_above():
    mu_c = (-1 / NU + math.sqrt(1 / NU**2 + 24)) / 8  # 0.53468
    below = [chaotic_lifetime(0.52, sd, 20000.0) for sd in range(8)]
    assert all(math.isinf(x) for x in below)  # the cycle is unstable: chaos persists
    s = make_system("potential", mu=0.52, nu=NU)
    lya = analysis.lyapunov_spectrum(s, dt=0.02, T=2000.0, transient=200.0, k=1, nseg=4)
    assert lya.exponents[0] > 0.05
    means = {}
    for mu in (0.5375, 0.545, 0.56):
        assert mu > mu_c
        life = np.array([chaotic_lifetime(mu, sd, 30000.0) for sd in range(16)])
        assert np.all(np.isfinite(life))            # every orbit ends on the stable cycle ...
        assert np.sum(life >= 200.0) >= 4           # ... many only after a long chaotic transient
        means[mu] = life.mean()
    assert means[0.5375] > means[0.56]  # the chaotic saddle leaks faster away from mu_c


@pytest.mark.slow
def test_geodesic_kappa_to_one_percent():
    for W in (0.3, 1.2):
        s = make_system("geodesic", W=W)
        r = analysis.lyapunov_spectrum(s, dt=s.default_dt, T=8000.0, nseg=10, seed=1)
        assert r.stderr[0] / math.sqrt(W) < 0.006
        assert abs(r.exponents[0] / math.sqrt(W) - KAPPA) < kappa_tolerance(r.stderr[0], W)


@pytest.mark.slow
def test_forward_adjoint_angle_equals_the_clv_angle_on_the_hinge_model():
    s = make_system("hinge", torque="self", mu=0.06, nu=NU)
    # alignment errors decay like exp(-(lambda1 - lambda2) t) = exp(-0.14 t): 250 time units
    kw = dict(dt=s.default_dt, T=100.0, every=10, transient=200.0, forward_transient=250.0,
              backward_transient=250.0, seed=2)
    a = analysis.hyperbolicity_angles(s, **kw)
    c = analysis.covariant_lyapunov_vectors(s, **kw)
    np.testing.assert_allclose(c.split_angles[:, 0], a.phi, atol=1e-6)
    assert c.exponents[0] > 0 and c.exponents[-1] < 0



@pytest.mark.slow
def test_twin_and_reduced_ode_give_the_same_physical_spectrum_at_small_r():
    pytest.importorskip("linkage.twin", reason="linkage.twin (the MuJoCo twin) is not there yet")
    mu, r = 0.12, 0.05
    twin = make_system("twin", torque="energy", mu=mu, nu=NU, r=r)
    ode = make_system("exact", torque="energy", mu=mu, nu=NU, r=r)
    hinge = make_system("hinge", torque="energy", mu=mu, nu=NU)
    dt = 0.01  # ten engine steps of the twin per step
    rt = analysis.lyapunov_spectrum(twin, dt=dt, T=200.0, transient=200.0, nseg=5, seed=0)
    ro = analysis.lyapunov_spectrum(ode, dt=ode.default_dt, T=1000.0, transient=200.0, nseg=5, seed=0)
    rh = analysis.lyapunov_spectrum(hinge, dt=hinge.default_dt, T=1000.0, transient=200.0, nseg=5, seed=0)
    assert rt.physical and rt.exponents.shape == (4,)
    for ref in (ro, rh):
        err = 3 * np.hypot(rt.stderr, ref.stderr) + 0.01
        assert np.all(np.abs(rt.exponents - ref.exponents) < err), (rt.exponents, ref.exponents, err)
    assert rt.exponents[3] == pytest.approx(-2 * mu, abs=0.01)
