"""The electronic twin's studies from the command line: ``python -m linkage.electronic {check,fig16,...}``.

Every subcommand prints a short text (or one JSON object with ``--json``); without ngspice the
ones that run it exit with status 2 and the one line that says how to install it.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from linkage.jsonutil import jsonable


def _check(a) -> dict[str, Any]:
    from linkage.electronic.dc import dc_check
    from linkage.electronic.elements import element_values, equation_parameters

    nominal = equation_parameters(element_values())
    hard = equation_parameters(element_values(R1=2500, R4=2500, R7=2500))
    out = {k: nominal[k] for k in ("mu", "nu", "gamma", "Omega", "t0_s", "mu_eff")}
    out["mu_R1_2500"] = hard["mu"]
    out["dc"] = dc_check(temp=a.temp)
    return out


def _fig16(a) -> dict[str, Any]:
    from linkage.electronic.dc import plot_fig16

    return {"out": str(plot_fig16(a.out))}


def _convergence(a) -> dict[str, Any]:
    from linkage.electronic.convergence import convergence_study, format_table

    s = convergence_study(T=a.T, nle=a.nle, seed=a.seed)
    if not a.json:
        print(format_table(s))
    return s


def _statistics(a) -> dict[str, Any]:
    from linkage.electronic.statistics import G_EDGES, statistics_comparison

    params = {"opamp": a.opamp, "nle": a.nle, "tmax": a.tmax, "reltol": a.reltol}
    r = statistics_comparison(T_spice=a.T_spice, T_27=a.T_27, chains=a.chains, nseg=a.nseg, seed=a.seed,
                              spice_params=params)
    if a.plot:
        from linkage.electronic.statistics import plot_histograms

        h = {"(27)": r["circuit"]["hist_G"], "ngspice, VCO phases": r["spice"]["hist_G"],
             "ngspice, demodulated": r["spice"]["hist_G_demod"]}
        title = (f"G at (30): ngspice {a.chains} x {a.T_spice:g} tau, (27) {a.chains} x {a.T_27:g} tau "
                 "(errors: jackknife over the orbits)")
        plot_histograms(a.plot, {k: (G_EDGES, *v) for k, v in h.items()}, title=title)
    if not a.json:
        z = r["comparison"]["z"]
        print(f"{'statistic':<14}{'ngspice':>22}{'(27)':>22}{'z':>7}")
        for k, v in r["spice"].items():
            if isinstance(v, tuple) and isinstance(v[0], float):
                ref = r["circuit"].get(k)
                rs = f"{ref[0]:.5f} ± {ref[1]:.5f}" if ref else ""
                zs = f"{z[k]:+.2f}" if k in z else ""
                print(f"{k:<14}{v[0]:>12.5f} ± {v[1]:.5f}{rs:>22}{zs:>7}")
        c = r["comparison"]
        print(f"G histogram: chi^2 = {c['hist_G_chi2']:.1f} over {c['hist_G_bins']} bins")
    return r


def _lyapunov(a) -> dict[str, Any]:
    from linkage.electronic.divergence import largest_exponent
    from linkage.electronic.system import make_circuit_spice

    s = make_circuit_spice(opamp=a.opamp, nle=a.nle, tmax=a.tmax, reltol=a.reltol)
    r = largest_exponent(s, T=a.T, interval=a.interval, d0=a.d0, chains=a.chains, seed=a.seed)
    if not a.json:
        print(f"lambda1 = {r.lam:.4f} ± {r.stderr:.4f} per tau ({r.T:g} tau x {a.chains} chains, "
              f"interval {r.interval:g}, d0 {r.d0:g}; {r.wall_s:.0f} s)")
    return r.as_dict()


def _trajectory(a) -> dict[str, Any]:
    from linkage.electronic.statistics import plot_theta_space
    from linkage.electronic.system import make_circuit_spice
    from linkage.reduced import make_reduced

    s = make_circuit_spice()
    x = s.initial_state(a.seed)
    X = s.trajectory(x, 0.0, 0.05, round(a.T / 0.05), 1)
    c = make_reduced("circuit")
    X27 = c.trajectory(x[:7], 0.0, 0.005, round(a.T / 0.05), 10)
    th = [s.observe(X)[f"theta_demod{k}"] for k in (1, 2, 3)]
    import numpy as np

    out = plot_theta_space(a.out, X, X27, np.stack(th, axis=1))
    return {"out": str(out), "T": a.T}


def _montecarlo(a) -> dict[str, Any]:
    from linkage.electronic.montecarlo import monte_carlo, run_study
    from linkage.outputs import atomic_path, check_output_file

    check_output_file(a.out, "--out", suffixes=(".json",))
    check_output_file(a.plot, "--plot", suffixes=(".png",))
    if a.from_file:
        r = json.loads(open(a.from_file, encoding="utf-8").read())
        _plot_study(a.plot, r)
        return {"plot": a.plot}

    def progress(*args) -> None:
        print(f"\rmonte carlo: {' '.join(str(x) for x in args[:-2])} {args[-2]}/{args[-1]} circuits",
              end="", file=sys.stderr, flush=True)

    if a.study is not None:
        names = None if a.study == "all" else tuple(a.study.split(","))
        r = run_study(names, n=a.n, T=a.T, seed=a.seed, progress=progress)
        summary: Any = {k: v["summary"]["fractions"] for k, v in r["configs"].items()}
    else:
        r = monte_carlo(n=a.n, tol_rc=a.tol, is_spread=a.is_spread, n_spread=a.n_spread,
                        temp_range=(a.tmin, a.tmax_c), T=a.T, seed=a.seed, trim=a.trim, progress=progress)
        summary = r["summary"]
    print(file=sys.stderr)
    if a.plot and a.study is not None:
        _plot_study(a.plot, r)
    if a.out:
        with atomic_path(a.out) as tmp:
            tmp.write_text(json.dumps(jsonable(r), indent=1) + "\n")
    if not a.json:
        print(json.dumps(jsonable(summary), indent=1))
    return r


def _plot_study(path: str | None, r: dict[str, Any]) -> None:
    """The Monte Carlo figure of a :func:`run_study` result (its circuits' mu_k and fates) as a PNG."""
    if not path:
        raise ValueError("--plot FILE.png is needed to draw the study")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from linkage.electronic.montecarlo import draw_montecarlo
    from linkage.outputs import atomic_path

    cfg = r["configs"]
    mus = {c["label"]: [m for x in c["circuits"] for m in x["mu_k"]] for c in cfg.values()}
    fig, axes = plt.subplots(1, 2, figsize=(11.0, 4.2))
    draw_montecarlo(axes, mus, {c["label"]: c["summary"] for c in cfg.values()})
    axes[0].set_title(r"$\mu_k$ of the drawn circuits (distribution)", fontsize=9)
    axes[1].set_title(f"fates of {r['n']} circuits per configuration (ngspice, {r['T']:g} τ)", fontsize=9)
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)


def build_parser() -> argparse.ArgumentParser:
    """The parser of ``python -m linkage.electronic``."""
    p = argparse.ArgumentParser(prog="python -m linkage.electronic", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)

    def add(name, fn, help_):
        sp = sub.add_parser(name, help=help_)
        sp.add_argument("--json", action="store_true", help="print one JSON object")
        sp.add_argument("--seed", type=int, default=0)
        sp.set_defaults(fn=fn)
        return sp

    def solver(sp):
        sp.add_argument("--opamp", choices=("ideal", "1pole"), default="ideal")
        sp.add_argument("--nle", choices=("pair", "poly"), default="pair")
        sp.add_argument("--tmax", type=float, default=1e-6, help="ngspice's largest step (s)")
        sp.add_argument("--reltol", type=float, default=1e-3)

    sp = add("check", _check, "(30) from the netlist's values, and the DC sweep against alpha U + beta U^3")
    sp.add_argument("--temp", type=float, default=27.0)
    sp = add("fig16", _fig16, "Fig. 16 redrawn (PNG)")
    sp.add_argument("--out", required=True)
    sp = add("convergence", _convergence, "trajectory against (23)/(24): orders in tmax and reltol")
    sp.add_argument("--T", type=float, default=5.0)
    sp.add_argument("--nle", choices=("pair", "poly"), default="poly")
    sp = add("statistics", _statistics, "statistics side by side with (27)")
    solver(sp)
    sp.add_argument("--T-spice", dest="T_spice", type=float, default=5000.0, help="tau per ngspice orbit")
    sp.add_argument("--T-27", dest="T_27", type=float, default=20000.0, help="tau per orbit of (27)")
    sp.add_argument("--chains", type=int, default=8, help="independent orbits of each")
    sp.add_argument("--nseg", type=int, default=8, help="segments in all (jackknife blocks)")
    sp.add_argument("--plot", help="PNG of the G histograms")
    sp = add("lyapunov", _lyapunov, "largest exponent from nearby runs")
    solver(sp)
    sp.add_argument("--T", type=float, default=1000.0)
    sp.add_argument("--interval", type=float, default=5.0)
    sp.add_argument("--d0", type=float, default=1e-4)
    sp.add_argument("--chains", type=int, default=2)
    sp = add("trajectory", _trajectory, "Fig. 22 (a), (d): the theta trajectory of (27), the VCOs, the demodulator")
    sp.add_argument("--T", type=float, default=1000.0)
    sp.add_argument("--out", required=True)
    sp = add("montecarlo", _montecarlo, "component tolerances and temperature -> (mu, nu, gamma); chaos kept?")
    sp.add_argument("--n", type=int, default=40)
    sp.add_argument("--tol", type=float, default=0.01, help="relative tolerance of R and C (uniform)")
    sp.add_argument("--is-spread", dest="is_spread", type=float, default=0.0, help="relative spread of IS")
    sp.add_argument("--n-spread", dest="n_spread", type=float, default=0.0, help="relative spread of N")
    sp.add_argument("--tmin", type=float, default=27.0, help="temperature range from (C)")
    sp.add_argument("--tmax-c", dest="tmax_c", type=float, default=27.0, help="temperature range to (C)")
    sp.add_argument("--T", type=float, default=300.0)
    sp.add_argument("--trim", action="store_true", help="trim R1, R4, R7 so that every mu_k is (30)'s")
    sp.add_argument("--study", default=None, help="run the configurations of docs/electronic.md instead: "
                    "'all' or names from linkage.electronic.montecarlo.STUDY, comma-separated")
    sp.add_argument("--out", default=None, help="write the whole result (JSON)")
    sp.add_argument("--plot", default=None, help="with --study or --from: the figure (PNG)")
    sp.add_argument("--from", dest="from_file", default=None, help="draw --plot from a study's JSON, run nothing")
    return p


def main(argv: list[str] | None = None) -> int:
    """Run one subcommand; 0 on success, 2 with one line on stderr when ngspice is missing or input is bad."""
    from linkage.electronic.ngspice import NgspiceError, NgspiceNotFound

    a = build_parser().parse_args(argv)
    try:
        out = a.fn(a)
    except (NgspiceNotFound, NgspiceError, ValueError, TypeError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if a.json:
        print(json.dumps(jsonable(out)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
