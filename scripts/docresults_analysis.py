"""The validation runs of docs/analysis.md and the twin runs of docs/twin.md, written to a results file.

Every number that the validation section of ``docs/analysis.md`` (the table, the full-space note,
chaos and the cycle) and the closure tables and zero-exponent paragraph of ``docs/twin.md`` quote
comes from a run here (group ``analysis`` or ``twin``), through the public API (``analysis.*`` on
``linkage.registry.make_system`` systems and on the analysis test systems of
``tests/analysis/testsystems.py``, loaded by path: they have no public home). Usage::

    .venv/bin/python scripts/docresults_analysis.py               # every row (minutes)
    .venv/bin/python scripts/docresults_analysis.py --group twin  # the twin rows only
    .venv/bin/python scripts/docresults_analysis.py --only lorenz --only maps

Each row records its numbers with their parameters, seed, wall time, load, date and versions;
``--only``/``--group`` rerun some rows and merge them into the file (written atomically). Progress
goes to stderr. ``scripts/docnumbers_analysis.py`` formats the file into the docs' blocks.
"""

from __future__ import annotations

import argparse
import datetime
import importlib.util
import json
import math
import os
import platform
import sys
import time
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "results" / "analysis_validation.json"
NU = 1.5


def _testsystems():
    """The analysis test systems (``tests/analysis/testsystems.py``), imported by path."""
    folder = str(ROOT / "tests" / "analysis")
    if folder not in sys.path:  # under its own name, as the tests import it (numba's cache keys on it)
        sys.path.insert(0, folder)
    return importlib.import_module("testsystems")


def _lya(r) -> dict:
    """The exponents, error bars and run settings of a Lyapunov result."""
    return {"exponents": [float(x) for x in r.exponents], "stderr": [float(x) for x in r.stderr],
            "sum": float(np.sum(r.exponents)), "mean_divergence": None if r.mean_divergence is None else float(r.mean_divergence),
            "T": float(r.T), "dt": float(r.dt), "ortho_every": int(r.ortho_every),
            "nseg": int(r.segments.shape[0]), "transient": float(r.transient),
            "tangent_transient": float(r.tangent_transient), "physical": bool(r.physical),
            "seed": r.seed, "wall_s": float(r.wall_s)}


def _ang(a) -> dict:
    """The angle statistics and run settings of an angle result."""
    return {**{k: float(v) for k, v in a.stats.items()}, "T": float(a.T), "dt": float(a.dt),
            "every": int(a.every), "physical": bool(a.physical),
            "lambda1_forward": float(a.lambda1_forward), "lambda1_adjoint": float(a.lambda1_adjoint),
            "wall_s": float(a.wall_s)}


def row_lorenz() -> dict:
    """Lorenz (10, 28, 8/3): full spectrum, its sum and the mean divergence."""
    import analysis
    s = _testsystems().lorenz()
    return _lya(analysis.lyapunov_spectrum(s, dt=0.01, T=2000.0, transient=20.0, physical=False, nseg=10,
                                           seed=0))


def row_rossler() -> dict:
    """Rössler (0.2, 0.2, 5.7): the sum of the exponents against the mean divergence."""
    import analysis
    s = _testsystems().rossler()
    return _lya(analysis.lyapunov_spectrum(s, dt=0.01, T=500.0, transient=50.0, physical=False, seed=0))


def row_henon_heiles() -> dict:
    """Hénon-Heiles at E = 0.15: the ± pairs of a Hamiltonian flow."""
    import analysis
    s = _testsystems().henon_heiles(0.15)
    return {"E": 0.15, **_lya(analysis.lyapunov_spectrum(s, dt=0.02, T=2000.0, physical=False, seed=0))}


def row_clorenz() -> dict:
    """Lorenz on a transversally unstable surface in R^4 (c = 5): physical and full spectra."""
    import analysis
    s = _testsystems().ConstrainedLorenz(c=5.0)
    kw = dict(dt=0.01, T=300.0, transient=10.0, seed=0)
    return {"c": 5.0, "physical": _lya(analysis.lyapunov_spectrum(s, physical=True, **kw)),
            "full": _lya(analysis.lyapunov_spectrum(s, physical=False, **kw))}


def row_maps() -> dict:
    """The Hénon map's and the perturbed cat map's angles, and the Hénon map's λ1, over 20000 iterations."""
    import analysis
    ts = _testsystems()
    n = 20000
    cat = analysis.hyperbolicity_angles(ts.cat_map(0.1), dt=1.0, T=n, every=1, transient=100, seed=0)
    hen = analysis.hyperbolicity_angles(ts.henon_map(), dt=1.0, T=n, every=1, transient=100, seed=0)
    lya = analysis.lyapunov_spectrum(ts.henon_map(), dt=1.0, T=n, transient=100, physical=False, seed=0)
    return {"iterations": n, "cat_eps": 0.1, "cat": _ang(cat), "henon": _ang(hen), "henon_lyapunov": _lya(lya)}


def _geodesic(W: float, T: float, nseg: int, seed: int, dt: float | None = None) -> dict:
    import analysis
    from linkage.registry import make_system
    s = make_system("geodesic", W=W)
    r = _lya(analysis.lyapunov_spectrum(s, dt=dt or s.default_dt, T=T, nseg=nseg, seed=seed))
    return {"W": W, "kappa": r["exponents"][0] / math.sqrt(W), "kappa_err": r["stderr"][0] / math.sqrt(W), **r}


def row_geodesic() -> dict:
    """κ = λ1/√W of the geodesic flow (8): the slow test's T = 8000, the fast test's T = 800, two dt."""
    runs = [_geodesic(W, 8000.0, 10, 1) for W in (0.3, 1.2)]
    runs += [_geodesic(W, 800.0, 8, 0) for W in (0.3, 1.2)]
    runs += [_geodesic(1.2, 3000.0, 10, 2, dt) for dt in (0.01, 0.005)]
    k = np.array([r["kappa"] for r in runs])
    e = np.array([r["kappa_err"] for r in runs])
    w = 1.0 / e**2
    mean = float(np.sum(w * k) / np.sum(w))
    chi2 = float(np.sum(((k - mean) / e) ** 2))
    return {"runs": runs, "kappa_weighted_mean": mean, "kappa_weighted_err": float(np.sum(w) ** -0.5),
            "scatter_over_errorbar": math.sqrt(chi2 / (len(runs) - 1))}


def row_hinge_energy() -> dict:
    """The hinge model with the energy law (15), μ = 0.12: physical spectrum; and unprojected, full space."""
    import analysis
    from linkage.registry import make_system
    mu = 0.12
    s = make_system("hinge", torque="energy", mu=mu, nu=NU)
    phys = _lya(analysis.lyapunov_spectrum(s, dt=s.default_dt, T=1000.0, transient=200.0, nseg=8, seed=0))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        u = make_system("hinge", torque="energy", mu=mu, nu=NU, project=False, on_drift="warn")
        full = _lya(analysis.lyapunov_spectrum(u, dt=u.default_dt, T=1000.0, transient=200.0, nseg=8,
                                               physical=False, seed=0))
    proj = _lya(analysis.lyapunov_spectrum(s, dt=s.default_dt, T=200.0, transient=200.0, nseg=4,
                                           physical=False, seed=0))
    W = mu / (2 * NU)
    return {"mu": mu, "nu": NU, "W": W, "kappa": phys["exponents"][0] / math.sqrt(W), "physical": phys,
            "full_unprojected": full, "full_projected": proj}


def _angles(name: str, mu: float, T: float, physical: bool = True, **kw) -> dict:
    import analysis
    from linkage.registry import make_system
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s = make_system(name, mu=mu, nu=NU, **kw)
        a = analysis.hyperbolicity_angles(s, dt=s.default_dt, T=T, transient=200.0, physical=physical, seed=0)
    return {"system": name, "mu": mu, **{k: v for k, v in kw.items() if k != "on_drift"}, **_ang(a)}


def row_angles() -> dict:
    """The angle criterion on the paper's systems: μ = 0.39, other cases, and the unprojected full space."""
    return {
        "potential_039": _angles("potential", 0.39, 2000.0),
        "hinge_self_039_T500": _angles("hinge", 0.39, 500.0, torque="self"),
        "hinge_self_039_T2000": _angles("hinge", 0.39, 2000.0, torque="self"),
        "hinge_energy_012": _angles("hinge", 0.12, 2000.0, torque="energy"),
        "hinge_energy_075": _angles("hinge", 0.75, 2000.0, torque="energy"),
        "hinge_self_006": _angles("hinge", 0.06, 2000.0, torque="self"),
        "potential_006": _angles("potential", 0.06, 2000.0),
        "full_energy_012": _angles("hinge", 0.12, 500.0, False, torque="energy", project=False, on_drift="warn"),
        "full_self_006": _angles("hinge", 0.06, 500.0, False, torque="self", project=False, on_drift="warn"),
        "full_self_039": _angles("hinge", 0.39, 500.0, False, torque="self", project=False, on_drift="warn"),
    }


def row_floquet() -> dict:
    """The uniform rotation of (21): Floquet exponents against the co-rotating frame, and μ_c."""
    import analysis
    from linkage.reduced.rotation import (
        FLOQUET_DT,
        floquet_at,
        mu_c_closed_form,
        rotating_frame_exponents,
    )

    def floq(mu):
        return floquet_at(mu, NU)

    dev = max(float(np.max(np.abs(np.sort(floq(mu).exponents)[::-1] - rotating_frame_exponents(mu))))
              for mu in (0.3, 0.6))
    mu_c = analysis.stability_threshold(lambda m: floq(m).leading, 0.5, 0.6, xtol=1e-9)
    return {"nu": NU, "dt": FLOQUET_DT, "max_deviation": dev, "mu_c": float(mu_c), "leading_0534": floq(0.534).leading,
            "mu_c_closed_form": mu_c_closed_form(NU)}


def row_cycle() -> dict:
    """Chaos and the cycle of (21) around μ_c: orbits below stay chaotic, above they end on the cycle."""
    import analysis
    from linkage.reduced.rotation import chaotic_lifetime
    from linkage.registry import make_system
    below_T, above_T, n_below, n_above = 20000.0, 30000.0, 8, 16
    below = [chaotic_lifetime(0.52, sd, below_T) for sd in range(n_below)]
    s = make_system("potential", mu=0.52, nu=NU)
    lya = _lya(analysis.lyapunov_spectrum(s, dt=0.02, T=2000.0, transient=200.0, k=1, nseg=4, seed=0))
    above = {}
    for mu in (0.535, 0.536, 0.5375, 0.54, 0.545, 0.56):
        life = [chaotic_lifetime(mu, sd, above_T) for sd in range(n_above)]
        print(f"  mu = {mu}: lifetimes {[round(x) for x in life]}", file=sys.stderr, flush=True)
        fin = np.array([x for x in life if math.isfinite(x)])
        above[str(mu)] = {"lifetimes": [x if math.isfinite(x) else None for x in life],
                          "n_finite": int(fin.size),
                          "mean": float(fin.mean()) if fin.size else None,
                          "mean_err": float(fin.std(ddof=1) / math.sqrt(fin.size)) if fin.size > 1 else None}
    return {"nu": NU, "below_mu": 0.52, "below_T": below_T, "below_chaotic": sum(math.isinf(x) for x in below),
            "below_n": n_below, "below_lyapunov": lya, "above_T": above_T, "above_n": n_above, "above": above}


def row_twin_r005() -> dict:
    """The twin at r = 0.05 with law (15), μ = 0.12, beside `exact` at r = 0.05 and the hinge model."""
    import analysis
    from linkage.registry import make_system
    mu, r = 0.12, 0.05
    twin = make_system("twin", torque="energy", mu=mu, nu=NU, r=r)
    ode = make_system("exact", torque="energy", mu=mu, nu=NU, r=r)
    hinge = make_system("hinge", torque="energy", mu=mu, nu=NU)
    return {"mu": mu, "r": r,
            "twin": _lya(analysis.lyapunov_spectrum(twin, dt=0.01, T=200.0, transient=200.0, nseg=5, seed=0)),
            "exact": _lya(analysis.lyapunov_spectrum(ode, dt=ode.default_dt, T=1000.0, transient=200.0, nseg=5,
                                                     seed=0)),
            "hinge": _lya(analysis.lyapunov_spectrum(hinge, dt=hinge.default_dt, T=1000.0, transient=200.0,
                                                     nseg=5, seed=0))}


def _twin_bias(T: float, t0: float) -> dict:
    """The twin without torque (W = 0.3): the zero exponents against the energy shear's bias ln(1 + T/t0)/T."""
    import analysis
    from linkage.registry import make_system
    W = 0.3
    s = make_system("twin", torque="none", W=W)
    r = _lya(analysis.lyapunov_spectrum(s, dt=0.01, T=T, ortho_every=100, nseg=10, tangent_transient=t0,
                                        seed=0))
    bias = math.log1p(r["T"] / t0) / r["T"]
    (l2, l3), (e2, e3) = r["exponents"][1:3], r["stderr"][1:3]
    return {"W": W, "bias": bias, "kappa": r["exponents"][0] / math.sqrt(W),
            "kappa_err": r["stderr"][0] / math.sqrt(W), "z_zero": [l2 / e2, l3 / e3],
            "z_after_bias": [(l2 - bias) / e2, (l3 + bias) / e3], **r}


def row_twin_bias_200() -> dict:
    """The twin's zero exponents at T = 200, t0 = 10 (the quick report's setting)."""
    return _twin_bias(200.0, 10.0)


def row_twin_bias_300() -> dict:
    """The twin's zero exponents at T = 300, t0 = 15."""
    return _twin_bias(300.0, 15.0)


def row_twin_bias_100() -> dict:
    """The twin's zero exponents at T = 100, t0 = 100."""
    return _twin_bias(100.0, 100.0)


#: The closure-modes table's twins (label -> make_twin keywords), law (18) at μ = 0.06.
MODE_TWINS = {"defaults (r 0.1, rod mass 0.01)": {}, "rod mass 0.001": {"rod_mass": 1e-3}, "r 0.05": {"r": 0.05},
              "r 0.2": {"r": 0.2}, "`regularizer=\"calibrated\"`": {"regularizer": "calibrated"}}
#: The residual table's twins: label -> make_twin keywords.
RESIDUAL_TWINS = {
    "defaults, MuJoCo's R": {}, "defaults, calibrated": {"regularizer": "calibrated"},
    **{f"rod mass 0.001, solref ({tau:g}, 1), {name}": {"rod_mass": 1e-3, "solref": (tau, 1.0), "regularizer": reg}
       for tau in (0.02, 0.04) for name, reg in (("MuJoCo's R", "mujoco"), ("calibrated", "calibrated"))},
}


def row_twin_closure() -> dict:
    """The closure modes at ``initial_state(0)`` and the residual and twin-exact distance over T = 10."""
    from linkage.compare.common import attractor_point, place_state, state_distance
    from linkage.registry import make_system
    from linkage.twin import closure_modes, make_twin
    modes = {label: closure_modes(make_twin(torque="self", **kw)).summary() for label, kw in MODE_TWINS.items()}
    T, r, mu = 10.0, 0.1, 0.06
    x0 = place_state(attractor_point("self", mu, NU), r)
    ex = make_system("exact", torque="self", mu=mu, nu=NU, r=r)
    xe = ex.advance(x0, 0.0, 0.001, round(T / 0.001))
    res = {}
    for label, kw in RESIDUAL_TWINS.items():
        tw = make_twin(torque="self", mu=mu, nu=NU, r=r, **kw)
        every = round(0.01 / tw.default_dt)
        X = tw.trajectory(x0, 0.0, tw.default_dt, round(T / 0.01), every)
        resid = tw.observe(X, 0.01 * np.arange(1, len(X) + 1))["residual"]
        res[label] = {**{k: list(v) if isinstance(v, tuple) else v for k, v in kw.items()},
                      "dt": tw.default_dt, "max_residual": float(np.max(resid)),
                      "distance_exact": float(state_distance(X[-1:], xe[None, :])[0]),
                      "final_state": [float(v) for v in X[-1]]}
        print(f"  {label}: residual {res[label]['max_residual']:.2g}, to exact {res[label]['distance_exact']:.3g}",
              file=sys.stderr, flush=True)
    return {"mu": mu, "nu": NU, "r": r, "T": T, "modes": modes, "residuals": res,
            "sampled_every": 0.01}


#: Every row: name -> (group, function).
ROWS: dict[str, tuple[str, Callable[[], dict]]] = {
    "lorenz": ("analysis", row_lorenz), "rossler": ("analysis", row_rossler),
    "henon_heiles": ("analysis", row_henon_heiles), "clorenz": ("analysis", row_clorenz),
    "maps": ("analysis", row_maps), "geodesic": ("analysis", row_geodesic),
    "hinge_energy": ("analysis", row_hinge_energy), "angles": ("analysis", row_angles),
    "floquet": ("analysis", row_floquet), "cycle": ("analysis", row_cycle), "twin_r005": ("analysis", row_twin_r005),
    "twin_closure": ("twin", row_twin_closure), "twin_bias_200": ("twin", row_twin_bias_200), "twin_bias_300": ("twin", row_twin_bias_300),
    "twin_bias_100": ("twin", row_twin_bias_100),
}
GROUPS = sorted({g for g, _ in ROWS.values()})


def _versions() -> dict:
    from importlib.metadata import PackageNotFoundError, version
    out = {"python": platform.python_version()}
    for pkg in ("numpy", "numba", "mujoco"):
        try:
            out[pkg] = version(pkg)
        except PackageNotFoundError:
            out[pkg] = None
    return out


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    """The command line; a bad ``--only`` or ``--group`` is refused before any run."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--only", action="append", default=[], metavar="NAME",
                   help=f"rerun only this row (repeatable): {', '.join(ROWS)}")
    p.add_argument("--group", action="append", default=[], choices=GROUPS, help="rerun only this group")
    p.add_argument("--out", type=Path, default=OUT, help="the results file (default %(default)s)")
    a = p.parse_args(argv)
    bad = [n for n in a.only if n not in ROWS]
    if bad:
        p.error(f"unknown --only {', '.join(bad)}; the rows are: {', '.join(ROWS)}")
    return a


def main(argv: list[str] | None = None) -> int:
    """Run the chosen rows and merge them into the results file."""
    a = parse_args(argv)
    names = list(dict.fromkeys(a.only + [n for n, (g, _) in ROWS.items() if g in a.group])) or list(ROWS)
    data = json.loads(a.out.read_text()) if a.out.is_file() else {}
    data.setdefault("rows", {})
    for name in names:
        print(f"[{name}] running ...", file=sys.stderr, flush=True)
        load0, t0, c0 = os.getloadavg(), time.perf_counter(), time.process_time()
        result = ROWS[name][1]()
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        result["meta"] = {"group": ROWS[name][0], "wall_s": wall, "cpu_s": cpu, "load_start": list(load0),
                          "load_end": list(os.getloadavg()), "cpus": os.cpu_count(),
                          "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
                          "versions": _versions(), "command": " ".join(["scripts/docresults_analysis.py",
                                                                        *(argv or sys.argv[1:])])}
        data["rows"][name] = result
        tmp = a.out.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(data, indent=1) + "\n")
        tmp.replace(a.out)
        print(f"[{name}] {wall:.1f} s wall, {cpu:.1f} s CPU, load {load0[0]:.1f} -> {os.getloadavg()[0]:.1f}",
              file=sys.stderr, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
