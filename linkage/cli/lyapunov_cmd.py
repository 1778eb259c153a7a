"""Lyapunov spectrum of a system by Benettin's QR method (physical tangent space unless --full-space).

Examples:
  linkage lyapunov --system hinge --torque energy --mu 0.12 --nu 1.5 --T 2000 --json
  linkage lyapunov --system geodesic --W 0.3 --T 1000 --plot geodesic_lyap.png
  linkage lyapunov --system hinge --torque self --mu 0.06 --full-space --json   (all 6 exponents)
"""

from __future__ import annotations

import argparse
from typing import Any

from linkage.cli.common import (
    CLIError,
    add_run_options,
    add_system_options,
    emit,
    make_system_from_args,
    positive_int,
    progress_bar,
    progress_callback,
)


def system_dt(system: Any, dt: float | None) -> float:
    """``dt`` if given, else the system's ``default_dt`` (0.01 if it has none)."""
    if dt is not None:
        if not dt > 0:
            raise CLIError(f"--dt must be > 0 (time units), got {dt}")
        return float(dt)
    return float(getattr(system, "default_dt", 0.01))


def register(p: argparse.ArgumentParser) -> None:
    """Add the options of ``linkage lyapunov`` to parser ``p``."""
    p.formatter_class = argparse.RawDescriptionHelpFormatter
    add_system_options(p)
    add_run_options(p, dt=None, T=1000.0, transient=100.0)
    g = p.add_argument_group("Lyapunov")
    g.add_argument("--k", type=positive_int, default=None,
                   help="number of exponents (default: all of the space: p physical, or n with --full-space)")
    g.add_argument("--ortho-every", type=positive_int, default=10,
                   help="steps between QR re-orthonormalisations (default: 10)")
    g.add_argument("--nseg", type=positive_int, default=10,
                   help="independent consecutive segments for the error bars (default: 10)")
    g.add_argument("--tangent-transient", type=float, default=None,
                   help="time for the random frame to align, not averaged (default: min(0.05 T, 100))")
    g.add_argument("--full-space", action="store_true",
                   help="the unrestricted spectrum of the whole state (constrained systems: includes "
                        "the non-physical directions)")
    g.add_argument("--plot", default=None, metavar="FILE.png",
                   help="draw the running estimates (convergence) with the final error bars")


def run(args: argparse.Namespace) -> int:
    """Run ``linkage lyapunov``; returns the exit status."""
    from analysis.lyapunov import lyapunov_spectrum

    system = make_system_from_args(args)
    dt = system_dt(system, args.dt)
    bar = progress_bar(0, "lyapunov", args, unit="interval")
    progress = progress_callback(bar)

    try:
        res = lyapunov_spectrum(system, dt=dt, T=args.T, k=args.k, transient=args.transient,
                                tangent_transient=args.tangent_transient, ortho_every=args.ortho_every,
                                physical=not args.full_space, nseg=args.nseg, seed=args.seed,
                                progress=progress)
    finally:
        bar.close()
    out = res.summary()
    if args.plot:
        plot_running(res, args.plot)
        out["plot"] = str(args.plot)
    emit(out, args)
    return 0 if res.complete else 130


def plot_running(res: Any, path: str) -> None:
    """Running estimates of every exponent against averaging time, final value +- stderr as a band."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for i in range(res.running.shape[1]):
        (line,) = ax.plot(res.running_t, res.running[:, i], lw=1.2, label=f"$\\lambda_{i + 1}$ = "
                          f"{res.exponents[i]:.4f} ± {res.stderr[i]:.1g}")
        ax.axhspan(res.exponents[i] - res.stderr[i], res.exponents[i] + res.stderr[i],
                   color=line.get_color(), alpha=0.2)
    ax.set_xlabel("averaging time")
    ax.set_ylabel("running estimate")
    space = "physical tangent space" if res.physical else "full space"
    ax.set_title(f"{res.system} {res.params}  ({space})", fontsize=8)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
