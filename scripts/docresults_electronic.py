"""The results file behind the numbers of docs/electronic.md: (30), DC sweep, convergence, statistics, exponents, variants.

Usage (ngspice on PATH; every ngspice run is one process, run one at a time here so that the
script takes one core; the whole script ~10-20 minutes on one core, longer beside other jobs)::

    .venv/bin/python scripts/docresults_electronic.py                      # every part
    .venv/bin/python scripts/docresults_electronic.py --only statistics    # one part (comma-separated)
    .venv/bin/python scripts/docresults_electronic.py --only elements,dc,convergence   # sections (1), (2): ~15 s

The parts (:data:`PARTS`) go into ``docs/results/electronic_checks.json``, each with its date,
wall time, load, machine and versions; a part run again replaces only its own entry.
``scripts/docnumbers_electronic.py`` formats them. The run lengths are those of the docs' tables
(:data:`RUNS`), stored with each part.
"""

from __future__ import annotations

import argparse
import datetime
import inspect
import json
import os
import platform
import shutil
import subprocess
import sys
import time
from collections.abc import Callable
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "docs" / "results"
CHECKS = RESULTS / "electronic_checks.json"
sys.path.insert(0, str(ROOT))

#: The run lengths of each part (tau), as docs/electronic.md quotes them.
RUNS: dict[str, dict[str, Any]] = {
    "statistics": {"chains": 8, "T_spice": 5000.0, "transient_spice": 50.0, "T_27": 20000.0,
                   "transient_27": 300.0, "window": 1000.0},
    "lyapunov": {"T": 1500.0, "chains": 2, "interval": 5.0, "d0": 1e-4, "T_d0": 600.0,
                 "d0s": [1e-3, 1e-4, 1e-6], "T_27": 1500.0, "chains_27": 2, "dt_27": 0.005,
                 "transient_27": 300.0, "T_benettin": 20000.0},
    "variants": {"chains": 4, "T": 2000.0, "segments_per_orbit": 5, "T_distance": 10.0},
}
#: The variants of the table: name -> keywords of ``make_circuit_spice`` (``stats``: run the orbits too).
VARIANTS: dict[str, dict[str, Any]] = {
    "poly": {"kw": {"nle": "poly"}, "stats": True},
    "1pole_1MHz": {"kw": {"opamp": "1pole", "GBW": 1e6}, "stats": True},
    "1pole_10MHz": {"kw": {"opamp": "1pole", "GBW": 1e7}, "stats": False},
}


def _ensemble(system, *, T: float, chains: int, nseg: int, transient: float,
              every: int = 1) -> tuple[dict[str, Any], list[dict[str, np.ndarray]]]:
    """:func:`linkage.electronic.statistics.ensemble_statistics`, one orbit at a time, and the orbits' observables.

    The same pooling, segments and jackknife; besides its keys, ``tau_int_W_orbits`` and
    ``tau_int_G_orbits``: each orbit's integrated autocorrelation time (tau).
    """
    from analysis.stats import integrated_autocorrelation_time
    from linkage.electronic.statistics import jackknife, orbit_observables

    dt = float(system.default_dt)
    obs = [orbit_observables(system, i, T=T, transient=transient, dt=dt, every=every) for i in range(chains)]
    per = max(1, nseg // chains)
    pooled = {k: np.concatenate([o[k] for o in obs]) for k in obs[0]}
    labels = np.concatenate([c * per + np.minimum(np.arange(len(o["W"])) * per // len(o["W"]), per - 1)
                             for c, o in enumerate(obs)])
    out: dict[str, Any] = {"segments": per * chains, "T": T, "chains": chains, "dt": dt * every}
    out.update(jackknife(pooled, labels))
    for key in ("W", "G"):
        taus = [float(integrated_autocorrelation_time(o[key], dt * every)) for o in obs]
        out[f"tau_int_{key}"] = float(np.mean(taus))
        out[f"tau_int_{key}_orbits"] = taus
    return out, obs


def _windows(obs: list[dict[str, np.ndarray]], *, sample_dt: float, window: float) -> dict[str, Any]:
    """Std G and the 5 % quantile of G over consecutive windows of ``window`` tau of the orbits ``obs``."""
    stds, q05 = [], []
    n = round(window / sample_dt)
    for o in obs:
        G = o["G"]
        for k in range(len(G) // n):
            g = G[k * n:(k + 1) * n]
            stds.append(float(np.std(g)))
            q05.append(float(np.quantile(g, 0.05)))
    return {"window": window, "n": len(stds), "G_std": [min(stds), max(stds)], "G_q0.05": [min(q05), max(q05)],
            "G_q0.05_sd": float(np.std(q05, ddof=1))}


def part_statistics() -> dict[str, Any]:
    """The defaults' statistics against (27): 8 x 5000 tau of ngspice, 8 x 20000 tau of (27), one block each."""
    from linkage.electronic.elements import element_values, equation_parameters
    from linkage.electronic.statistics import compare
    from linkage.electronic.system import make_circuit_spice
    from linkage.reduced import make_reduced

    r = RUNS["statistics"]
    spice = make_circuit_spice()
    p = {k: spice.params[k] for k in ("mu", "nu", "gamma", "Omega")}
    ref = make_reduced("circuit", **p)
    every = round(spice.default_dt / ref.default_dt)
    t0 = time.perf_counter()
    a, _ = _ensemble(spice, T=r["T_spice"], chains=r["chains"], nseg=r["chains"], transient=r["transient_spice"])
    wall_spice = time.perf_counter() - t0
    b, obs27 = _ensemble(ref, T=r["T_27"], chains=r["chains"], nseg=r["chains"], transient=r["transient_27"],
                         every=every)
    eq = equation_parameters(element_values())
    return {"runs": r, "params": p, "spice_settings": spice.generator.settings(), "dt_27": ref.default_dt,
            "sample_dt": spice.default_dt, "spice": a, "circuit": b, "comparison": compare(a, b),
            "wall_spice_s": wall_spice, "mu_eff": eq["mu_eff"], "mu": eq["mu"],
            "windows_27": _windows(obs27, sample_dt=ref.default_dt * every, window=r["window"])}


def part_lyapunov() -> dict[str, Any]:
    """lambda_1: ngspice from nearby runs (defaults; three d0), (27) from nearby runs (three d0) and by Benettin."""
    import analysis
    from linkage.electronic.divergence import largest_exponent
    from linkage.electronic.system import make_circuit_spice
    from linkage.reduced import make_reduced

    r = RUNS["lyapunov"]
    spice = make_circuit_spice()
    out: dict[str, Any] = {"runs": r}
    out["spice"] = largest_exponent(spice, T=r["T"], interval=r["interval"], d0=r["d0"], chains=r["chains"],
                                    workers=1).as_dict()
    out["spice_d0"] = {f"{d0:g}": largest_exponent(spice, T=r["T_d0"], interval=r["interval"], d0=d0,
                                                   chains=r["chains"], workers=1).as_dict() for d0 in r["d0s"]}
    c = make_reduced("circuit")
    out["circuit_d0"] = {f"{d0:g}": largest_exponent(c, T=r["T_27"], interval=r["interval"], d0=d0,
                                                     dt=r["dt_27"], chains=r["chains_27"],
                                                     transient=r["transient_27"], workers=1).as_dict()
                         for d0 in r["d0s"]}
    t0 = time.perf_counter()
    ly = analysis.lyapunov_spectrum(c, dt=r["dt_27"], T=r["T_benettin"], transient=r["transient_27"], seed=0)
    out["benettin"] = {"lambda1": float(ly.exponents[0]), "lambda1_err": float(ly.stderr[0]),
                       "exponents": [float(v) for v in ly.exponents], "stderr": [float(v) for v in ly.stderr],
                       "T": r["T_benettin"], "dt": r["dt_27"], "wall_s": time.perf_counter() - t0}
    return out


def part_variants() -> dict[str, Any]:
    """The polynomial element and single-pole op-amps: statistics of 4 x 2000 tau, distance from the defaults after 10 tau."""
    from linkage.electronic.system import make_circuit_spice

    r = RUNS["variants"]
    base = make_circuit_spice()
    x = base.initial_state(0)
    n = round(r["T_distance"] / base.default_dt)
    xb = base.advance(x, 0.0, base.default_dt, n)
    out: dict[str, Any] = {"runs": r, "variants": {}}
    for name, v in VARIANTS.items():
        s = make_circuit_spice(**v["kw"])
        xv = s.advance(x, 0.0, s.default_dt, n)
        row: dict[str, Any] = {"kw": v["kw"], "distance": float(np.abs(xv[:7] - xb[:7]).max()),
                               "settings": s.generator.settings()}
        if v["stats"]:
            t0 = time.perf_counter()
            row["stats"], _ = _ensemble(s, T=r["T"], chains=r["chains"], nseg=r["chains"] * r["segments_per_orbit"],
                                     transient=50.0)
            row["wall_s"] = time.perf_counter() - t0
        out["variants"][name] = row
    return out


#: The linear conductance of the "purely cubic" element (S; the diodes' alpha is 1/2602 S).
CUBIC_ALPHA = 1e-12


def _mu1(values: dict[str, float], nle: str = "pair") -> float:
    from linkage.electronic.elements import equation_parameters

    return float(equation_parameters(values, nle)["mu_k"][0])


def part_sensitivity() -> dict[str, Any]:
    """D mu_1 / d ln(value) of (26) at the nominal elements; the NIC's terms; the same for a purely cubic element."""
    from linkage.electronic.elements import (
        element_values,
        elements_for,
        equation_parameters,
        subsystems,
    )
    from linkage.electronic.montecarlo import RC_ELEMENTS, sensitivities

    base = element_values()
    s1 = subsystems(base)[0]
    pref = _mu1(base) / (s1.g * s1.R - s1.alpha * s1.R - 1)       # mu = pref (g R - alpha R - 1)
    tiny = CUBIC_ALPHA                                        # (26) needs alpha > 0: a negligible one
    cubic = element_values(ALPHA1=tiny, ALPHA2=tiny, ALPHA3=tiny)
    cubic.update(elements_for(cubic, mu=_mu1(base), nle="poly"))
    sc = subsystems(cubic, "poly")[0]
    h = 1e-4
    d_cubic = (_mu1({**cubic, "R1": cubic["R1"] * (1 + h)}, "poly")
               - _mu1({**cubic, "R1": cubic["R1"] * (1 - h)}, "poly")) / (2 * h)
    return {"sensitivities": sensitivities(), "rc_elements": list(RC_ELEMENTS), "mu1": _mu1(base),
            "mu_eff": float(equation_parameters(base)["mu_eff"]),
            "prefactor": pref, "gR": s1.g * s1.R, "alphaR": s1.alpha * s1.R, "C_nF": s1.C * 1e9, "R1": s1.R1,
            "cubic": {"alpha": tiny, "mu1": _mu1(cubic, "poly"), "gR": sc.g * sc.R, "R1": cubic["R1"], "dmu_dlnR1": d_cubic},
            "GBW_lag": {"GBW": 1e6, "C_extra_nF": 4 / (2 * np.pi * 1e6 * s1.R1) * 1e9}}


def part_elements() -> dict[str, Any]:
    """(30) from the netlist's values through (26), both elements; the diode pair's fit and temperature law."""
    from linkage.catalog import PAPER
    from linkage.electronic.elements import diode_pair_taylor, element_values, equation_parameters

    v = element_values()
    keys = ("mu", "nu", "gamma", "Omega", "mu_eff")
    eq = {nle: {k: float(equation_parameters(v, nle)[k]) for k in keys} for nle in ("pair", "poly")}
    hard = {nle: float(equation_parameters(element_values(R1=2500, R4=2500, R7=2500), nle)["mu"])
            for nle in ("pair", "poly")}
    a27, b27 = diode_pair_taylor(v["IS1"], v["N1"], 27.0)
    a35, _ = diode_pair_taylor(v["IS1"], v["N1"], 35.0)
    h = 0.05                                                 # K: the central difference of dmu/dT
    dmu_dT = (equation_parameters(element_values(TEMP=27.0 + h))["mu"]
              - equation_parameters(element_values(TEMP=27.0 - h))["mu"]) / (2 * h)
    return {"netlist": eq, "mu_R1_2500": hard, "R1_hard": 2500.0, "A0": v["A0"],
            "paper": {k: PAPER[f"circuit_{k}"].value for k in ("mu", "nu", "gamma", "Omega")},
            "paper_mu_R1_2500": PAPER["circuit_mu_nonhyperbolic"].value,
            "IS": v["IS1"], "N": v["N1"], "alpha": v["ALPHA1"], "beta": v["BETA1"],
            "alpha_taylor": a27, "beta_taylor": b27, "alpha_35_over_27": a35 / a27,
            "dmu_dT": float(dmu_dT), "dT": h}


#: The DC sweep's temperatures (C) and the voltage (V) where the pair is compared beyond the working range.
DC_TEMPS = (27.0, 35.0)
DC_FAR = 0.06


def part_dc() -> dict[str, Any]:
    """The pair's ngspice .dc sweep against its formula and alpha U + beta U^3 (``dc.dc_check``), and at 60 mV."""
    from linkage.electronic.dc import WORKING_RANGE, dc_check, dc_sweep
    from linkage.electronic.elements import element_values, thermal_voltage

    v = element_values()
    U, cur = dc_sweep(umin=-DC_FAR, umax=DC_FAR, ustep=DC_FAR / 60)
    i = int(np.argmin(np.abs(U - DC_FAR)))
    cubic = v["ALPHA1"] * U[i] + v["BETA1"] * U[i] ** 3
    x = WORKING_RANGE / (v["N1"] * thermal_voltage(27.0))
    return {"checks": {f"{t:g}": dc_check(temp=t) for t in DC_TEMPS}, "alpha": v["ALPHA1"], "beta": v["BETA1"],
            "far": {"U": float(U[i]), "rel_dev": float((cur[i] - cubic) / cubic)},
            "u5_term": x**2 / 20, "umax": WORKING_RANGE}


def part_convergence() -> dict[str, Any]:
    """``convergence.convergence_study`` (polynomial element, one ngspice run at a time) and (27) against the pair."""
    from linkage.electronic.convergence import START_TRANSIENT, convergence_study, start_state
    from linkage.electronic.generator import Generator
    from linkage.electronic.reference import reference_state
    from linkage.reduced import make_reduced

    study = convergence_study(workers=1)
    T, dt = study["T"], 0.0005                  # the study's RK4 step of (27)
    x, pair = start_state(study["seed"]), Generator(variants={"nle": "pair"})
    c27 = make_reduced("circuit", **{k: pair.equations[k] for k in ("mu", "nu", "gamma", "Omega")})
    x27 = c27.advance(x, START_TRANSIENT, dt, round(T / dt))
    ref = reference_state(pair, x, START_TRANSIENT, T)
    study["model"]["nominal_pair_vs_27"] = float(np.abs(ref[:7] - x27).max())
    gen = Generator()
    rtol = inspect.signature(reference_state).parameters["rtol"].default
    return {"study": study, "dt_27": dt, "reference_rtol": rtol, "t0_s": gen.norm.t0, "F5": gen.values["F5"],
            "defaults": gen.settings()}


#: Each part: its function, by the name ``--only`` takes.
PARTS: dict[str, Callable[[], dict]] = {"elements": part_elements, "dc": part_dc, "convergence": part_convergence,
                                        "sensitivity": part_sensitivity, "statistics": part_statistics,
                                        "lyapunov": part_lyapunov, "variants": part_variants}


def _ngspice_version() -> str | None:
    exe = os.environ.get("NGSPICE") or shutil.which("ngspice")
    if not exe:
        return None
    try:
        out = subprocess.run([exe, "-v"], capture_output=True, text=True, timeout=30).stdout
    except (OSError, subprocess.SubprocessError):
        return None
    return next((ln.strip(" *") for ln in out.splitlines() if "ngspice-" in ln), None)


def _meta() -> dict[str, Any]:
    """Date, machine, load and versions of a run."""
    vers: dict[str, Any] = {}
    for pkg in ("numpy", "numba", "scipy"):
        try:
            vers[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            vers[pkg] = None
    vers["ngspice"] = _ngspice_version()
    return {"date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
            "machine": platform.processor() or platform.machine(), "cpus": os.cpu_count(),
            "load_start": list(os.getloadavg()), "python": platform.python_version(), "versions": vers}


def run_parts(names: list[str], path: Path = CHECKS) -> Path:
    """Compute the parts ``names`` and store each, with its run's metadata, in ``path`` (others kept)."""
    from linkage.jsonutil import jsonable

    unknown = sorted(set(names) - set(PARTS))
    if unknown:
        raise SystemExit(f"unknown part(s) {', '.join(unknown)}; choose from {', '.join(PARTS)}")
    for name in names:
        meta = _meta()
        t0 = time.perf_counter()
        c0 = time.process_time()
        ch0 = os.times()
        result = PARTS[name]()
        ch1 = os.times()
        meta.update(wall_s=time.perf_counter() - t0, cpu_s=time.process_time() - c0,
                    children_cpu_s=(ch1.children_user + ch1.children_system) - (ch0.children_user + ch0.children_system),
                    load_end=list(os.getloadavg()), command=f"scripts/docresults_electronic.py --only {name}")
        data = json.loads(path.read_text()) if path.is_file() else {"format": "electronic-checks", "parts": {}}
        data["parts"][name] = jsonable({"meta": meta, **result})   # read again: another run may have added a part
        path.write_text(json.dumps(data, indent=1, ensure_ascii=False) + "\n")
        print(f"{name}: {meta['wall_s']:.0f} s", file=sys.stderr)
    return path


def main(argv: list[str] | None = None) -> int:
    """The command line (see the module docstring)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", default=None, help=f"comma-separated parts: {', '.join(PARTS)} (default: all)")
    a = ap.parse_args(argv)
    names = list(PARTS) if a.only is None else [n for n in a.only.split(",") if n]
    print(f"wrote {run_parts(names).relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
