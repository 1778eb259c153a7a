"""Lyapunov spectrum of a system by Benettin's QR method (physical tangent space unless --full-space).

Examples
--------
  linkage lyapunov --system hinge --torque energy --mu 0.12 --nu 1.5 --T 2000 --json
  linkage lyapunov --system geodesic --W 0.3 --T 1000 --plot geodesic_lyap.png
  linkage lyapunov --system hinge --torque self --mu 0.06 --full-space --json   (all 6 exponents)
  linkage lyapunov --system circuit-spice --T 1000 --json   (lambda_1 from nearby runs: no tangent map)
"""

from __future__ import annotations

import argparse
from typing import Any

from linkage.catalog import NO_TANGENT_SYSTEMS
from linkage.cli.common import (
    FIGURE_SUFFIXES,
    CLIError,
    add_plot_option,
    add_run_options,
    add_system_options,
    check_output_file,
    check_time,
    emit,
    finite_float,
    make_system_from_args,
    positive_int,
    progress_bar,
    progress_callback,
    resolve_dt,
    run_steps,
)


def plan(args: argparse.Namespace, system: Any) -> tuple[float, float]:
    """Check the run before it starts; returns ``(dt, planned steps)`` (CLIError naming the option).

    Steps: the transient, the tangent transient and T (each in steps of dt), as
    :func:`analysis.lyapunov.lyapunov_spectrum` takes them.
    """
    dt, dt_words = resolve_dt(system, args.dt)
    T = check_time(args.T, "--T", positive=True)
    transient = check_time(args.transient, "--transient")
    tt = min(0.05 * T, 100.0) if args.tangent_transient is None else args.tangent_transient
    tt = check_time(tt, "--tangent-transient")
    if args.ortho_every is None:  # 10 steps, or the system's shortest QR interval (the twin: 0.1)
        args.ortho_every = max(10, round(getattr(system, "ortho_time", 0.0) / dt))
    tau = dt * args.ortho_every
    if not T / (args.nseg * tau) >= 0.5:  # (no round(): the ratio may overflow to inf)
        raise CLIError(f"--T {T:g} is shorter than --nseg {args.nseg} intervals of {dt_words} x "
                       f"--ortho-every {args.ortho_every} = {tau:.3g}: no interval would be averaged; "
                       "lengthen --T or lower --nseg/--ortho-every/--dt")
    steps = run_steps(args, system, dt, dt_words, [("--transient", transient, 1),
                                                   ("--tangent-transient", tt, 1), ("--T", T, 1)])
    return dt, steps


def register(p: argparse.ArgumentParser) -> None:
    """Add the options of ``linkage lyapunov`` to parser ``p``."""
    p.formatter_class = argparse.RawDescriptionHelpFormatter
    add_system_options(p)
    add_run_options(p, dt=None, T=1000.0, transient=100.0)
    g = p.add_argument_group("Lyapunov")
    g.add_argument("--k", type=positive_int, default=None,
                   help="number of exponents (default: all of the space: p physical, or n with --full-space)")
    g.add_argument("--ortho-every", type=positive_int, default=None,
                   help="steps between QR re-orthonormalisations (default: 10, or as many as the "
                        "system's shortest QR interval takes: the twin's is 0.1 time units)")
    g.add_argument("--nseg", type=positive_int, default=10,
                   help="independent consecutive segments for the error bars (default: 10)")
    g.add_argument("--tangent-transient", type=finite_float, default=None,
                   help="time for the random frame to align, not averaged (default: min(0.05 T, 100))")
    g.add_argument("--full-space", action="store_true",
                   help="the unrestricted spectrum of the whole state (constrained systems: the "
                        "unprojected tangent map, with the two non-physical exponents)")
    add_plot_option(g, "draw the running estimates (convergence) with the final error bars")


def run(args: argparse.Namespace) -> int:
    """Run ``linkage lyapunov``; returns the exit status."""
    from analysis.lyapunov import lyapunov_spectrum
    from linkage import figures

    check_output_file(args.plot, "--plot", suffixes=FIGURE_SUFFIXES)
    if args.system in NO_TANGENT_SYSTEMS:
        return run_divergence(args)
    system = make_system_from_args(args)
    dt, steps = plan(args, system)
    bar = progress_bar(0, "lyapunov", args, unit="interval", steps=steps)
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
        figures.lyapunov_running(res, args.plot)
        out["plot"] = str(args.plot)
    emit(out, args)
    return 0 if res.complete else 130


#: Renormalisation interval of the nearby runs when --ortho-every is not given (time units).
DIVERGENCE_INTERVAL = 5.0


def run_divergence(args: argparse.Namespace) -> int:
    """``linkage lyapunov`` for a system without tangent map: lambda_1 from the divergence of nearby runs.

    :func:`linkage.electronic.largest_exponent`: a run and a copy displaced by 1e-4, renormalised
    every ``--ortho-every`` steps (default :data:`DIVERGENCE_INTERVAL`), error bar from ``--nseg``
    batches. Options of the tangent method (--full-space, --k above 1, --plot,
    --tangent-transient) are refused by name.
    """
    from linkage.electronic import largest_exponent

    for flag, given in (("--full-space", args.full_space), ("--plot", args.plot is not None),
                        ("--k", args.k not in (None, 1)), ("--tangent-transient", args.tangent_transient is not None)):
        if given:
            raise CLIError(f"{flag} applies to the tangent method; --system {args.system} has no tangent map "
                           "and gives lambda_1 alone, from the divergence of nearby runs")
    system = make_system_from_args(args)
    dt, dt_words = resolve_dt(system, args.dt)
    T = check_time(args.T, "--T", positive=True)
    transient = check_time(args.transient, "--transient")
    every = args.ortho_every or max(1, round(DIVERGENCE_INTERVAL / dt))
    interval = every * dt
    if not T / interval >= args.nseg:
        raise CLIError(f"--T {T:g} holds fewer than --nseg {args.nseg} intervals of {dt_words} x --ortho-every "
                       f"{every} = {interval:.3g}; lengthen --T or lower --nseg/--ortho-every")
    # two runs (the reference and the displaced copy) over the transient and T
    steps = run_steps(args, system, dt, dt_words, [("--transient", transient, 2), ("--T", T, 2)])
    bar = progress_bar(0, "lyapunov (nearby runs)", args, unit="interval", steps=steps)
    try:
        res = largest_exponent(system, T=T, interval=interval, transient=transient, seed=args.seed, dt=dt,
                               nbatch=args.nseg, progress=progress_callback(bar))
    finally:
        bar.close()
    out: dict[str, Any] = {"exponents": [res.lam], "stderr": [res.stderr], "physical": True,
                           "method": "divergence of nearby runs (no tangent map)", "dt": dt, "nseg": args.nseg,
                           **res.as_dict()}
    out["T"] = res.T
    emit(out, args)
    return 0
