"""Monte Carlo of built devices: the fraction whose attractor stays chaotic and hyperbolic under manufacturing tolerances and bearing friction.

Examples
--------
  linkage robustness --system twin --samples 16 --T 40 --seed 0 --json
  linkage robustness --torque energy --mu 0.12 --tol-friction 0.05 --out mc/   (figures + summary)
  linkage robustness --system circuit-spice --samples 20 --tol-rc 0.01 --json  (component Monte Carlo)
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

from linkage.catalog import PAPER_MU, PAPER_NU, TOLERANCE_DEFAULTS, TOLERANCES
from linkage.cli.common import (
    CLIError,
    add_cluster_options,
    add_max_steps_option,
    add_output_options,
    add_parameter_option,
    add_torque_option,
    check_cluster_options,
    check_steps,
    check_time,
    emit,
    finite_float,
    int_in,
    positive_int,
    seed_type,
)
from linkage.robustness.measure import ANGLE_ALIGN
from linkage.robustness.montecarlo import IDEAL_SEEDS

#: The systems this command runs: the MuJoCo twin, and the electronic twin's component Monte Carlo.
ROBUST_SYSTEMS = ("twin", "circuit-spice")
#: Engine runs per nominal engine step of a device (the tangent maps' finite differences: 4 + 1).
FD_FACTOR = 5


def register(p: argparse.ArgumentParser) -> None:
    """Add the options of ``linkage robustness`` to parser ``p``."""
    p.formatter_class = argparse.RawDescriptionHelpFormatter
    g = p.add_argument_group("system")
    g.add_argument("--system", choices=ROBUST_SYSTEMS, default="twin",
                   help="twin: the MuJoCo twin with drawn imperfections; circuit-spice: the chaos "
                        "generator's component Monte Carlo (linkage.electronic.montecarlo) (default: twin)")
    add_torque_option(g, laws=("energy", "self"), default="self", default_text="self")
    add_parameter_option(g, "mu", default_text="the law's paper value")
    add_parameter_option(g, "nu", default_text=f"{PAPER_NU:g}")
    r = p.add_argument_group("run")
    r.add_argument("--samples", type=positive_int, default=16, help="built devices (default: 16)")
    r.add_argument("--T", type=finite_float, default=40.0,
                   help="averaging time of each device's spectrum and angles (twin), or its run (circuit, "
                        "tau) (default: 40; circuit: 300)")
    r.add_argument("--transient", type=finite_float, default=150.0,
                   help="the ideal twin's time onto its attractor, where each device starts (default: 150)")
    r.add_argument("--settle", type=finite_float, default=30.0,
                   help="each device's own time before it is measured (default: 30)")
    r.add_argument("--angle-align", type=finite_float, default=ANGLE_ALIGN,
                   help=f"alignment of the angle criterion's vectors at both ends, time units "
                        f"(default: {ANGLE_ALIGN:g}; shorter leaves the smallest angles unconverged)")
    r.add_argument("--seed", type=seed_type, default=0, help="seed of the draws and orbits (default: 0)")
    r.add_argument("--ideal-seeds", type=int_in(0, 1000), default=IDEAL_SEEDS,
                   help=f"orbits of the ideal twin measured beside the devices, the reference of the q0.1 %% "
                        f"histogram, 0..1000 (default: {IDEAL_SEEDS})")
    add_max_steps_option(r)
    add_cluster_options(r, workers_default="the machine's cores")
    r.add_argument("--inline", action="store_true", help="run the devices here, one after the other (no Dask)")
    r.add_argument("--out", default=None, metavar="DIR",
                   help="write the figures and summary.json in DIR (created if its parent exists); the "
                        "finished devices are kept in DIR/devices, so the same command resumes")
    t = p.add_argument_group("tolerances (twin)")
    for name, prm in TOLERANCES.items():
        t.add_argument(prm.flag, dest=f"tol_{name}", type=finite_float, default=TOLERANCE_DEFAULTS[name],
                       help=f"{prm.help} [{prm.unit}] (default: {TOLERANCE_DEFAULTS[name]:g})")
    c = p.add_argument_group("tolerances (circuit-spice)")
    c.add_argument("--tol-rc", type=finite_float, default=0.01, help="relative tolerance of R and C (default: 0.01)")
    c.add_argument("--tol-is", type=finite_float, default=0.0, help="relative spread of the diodes' IS (default: 0)")
    c.add_argument("--tol-n", type=finite_float, default=0.0, help="relative spread of the diodes' N (default: 0)")
    add_output_options(p)


def _out_dir(text: str | None) -> Path | None:
    if text is None:
        return None
    d = Path(text)
    if d.exists() and not d.is_dir():
        raise CLIError(f"--out {d} exists and is not a folder")
    if not d.parent.is_dir():
        raise CLIError(f"--out {d}: its parent folder {d.parent} does not exist")
    return d


def _twin(args: argparse.Namespace) -> dict[str, Any]:
    from linkage.robustness.measure import Settings
    from linkage.robustness.montecarlo import monte_carlo
    from linkage.robustness.tolerances import Case, Tolerances

    mu = PAPER_MU[args.torque] if args.mu is None else args.mu
    nu = PAPER_NU if args.nu is None else args.nu
    case = Case(args.torque, mu, nu)
    tol = Tolerances(**{k: getattr(args, f"tol_{k}") for k in TOLERANCES})
    T = check_time(args.T, "--T", positive=True)
    settings = Settings(T=T, transient=check_time(args.transient, "--transient"),
                        settle=check_time(args.settle, "--settle"), tangent_transient=min(10.0, 0.25 * T),
                        angle_align=check_time(args.angle_align, "--angle-align"))
    per = settings.engine_steps() * FD_FACTOR
    check_steps(args, [(f"--T {T:g} (one device, with its finite differences)", per)],
                unit="engine steps of 0.001", fix="shorten --T/--transient/--settle")
    out = _out_dir(args.out)
    if out is not None:
        out.mkdir(exist_ok=True)
    res = monte_carlo(case, tol, args.samples, settings, args.seed, store=None if out is None else out / "devices",
                      inline=args.inline, scheduler=args.scheduler, workers=args.workers,
                      progress=not args.quiet, ideal_seeds=args.ideal_seeds)
    if out is not None:
        from linkage.robustness.figures import q001_histogram, write_summary

        res["figures"] = [str(q001_histogram(res, out / "q001_histogram.png"))]
        res["summary_path"] = str(write_summary(res, out / "summary.json"))
    return res


def _circuit(args: argparse.Namespace) -> dict[str, Any]:
    from linkage.electronic.montecarlo import monte_carlo
    from linkage.robustness.montecarlo import wilson

    for flag, v in (("--tol-rc", args.tol_rc), ("--tol-is", args.tol_is), ("--tol-n", args.tol_n)):
        if not 0.0 <= v < 1.0:
            raise CLIError(f"{flag} must be a relative tolerance in [0, 1), got {v!r}")
    if args.mu is not None or args.nu is not None or args.out is not None:
        raise CLIError("--mu, --nu and --out apply to --system twin; the circuit's parameters come from its "
                       "components (--tol-rc, --tol-is, --tol-n)")
    T = 300.0 if args.T == 40.0 else check_time(args.T, "--T", positive=True)
    res = monte_carlo(args.samples, tol_rc=args.tol_rc, is_spread=args.tol_is, n_spread=args.tol_n, T=T,
                      seed=args.seed, workers=args.workers)
    fates = [c["fate"] for c in res["circuits"]]
    n = len(fates)
    nh = fates.count("chaotic, near the surface")
    nc = sum(f.startswith("chaotic") for f in fates)
    rates = [c["rate"] for c in res["circuits"] if "rate" in c and c["fate"].startswith("chaotic")]
    lo, hi = wilson(nh, n)
    mean = sum(rates) / len(rates) if rates else math.nan
    std = (math.sqrt(sum((x - mean) ** 2 for x in rates) / (len(rates) - 1)) if len(rates) > 1 else math.nan)
    return {"system": "circuit-spice", "samples": n, "fraction_hyperbolic": nh / n, "ci_low": lo, "ci_high": hi,
            "fraction_chaotic": nc / n, "lambda1_mean": mean, "lambda1_std": std, "phi_q001_median": None,
            "tolerances": {"rc": args.tol_rc, "is": args.tol_is, "n": args.tol_n}, "T": T, "seed": args.seed,
            "fates": {f: fates.count(f) for f in sorted(set(fates))},
            "notes": "hyperbolic = chaotic near the surface (linkage.electronic.montecarlo's fate); lambda1 = "
                     "the separation rate of two nearby runs per tau; the angle criterion is not run",
            "summary": res["summary"]}


def run(args: argparse.Namespace) -> int:
    """Run ``linkage robustness``; returns the exit status."""
    check_cluster_options(args, "devices")
    res = _twin(args) if args.system == "twin" else _circuit(args)
    if args.system == "twin" and not args.json:
        res = {k: v for k, v in res.items() if k != "devices"}
    emit(res, args)
    return 0
