"""Angle criterion of hyperbolicity: statistics and histogram of the angles phi between the unstable direction and the stable+neutral subspace.

Examples
--------
  linkage angles --system potential --mu 0.39 --nu 1.5 --T 2000 --json
  linkage angles --system hinge --torque energy --mu 0.12 --plot angles.png
  linkage angles --system hinge --torque self --mu 0.06 --full-space --json   (the paper's 6-D space)
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from analysis.angles import ALIGN_EFOLDS_MIN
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
    int_in,
    make_system_from_args,
    positive_int,
    progress_bar,
    progress_callback,
    refuse_without_tangent,
    resolve_dt,
    run_steps,
)


def plan(args: argparse.Namespace, system: Any) -> tuple[float, float]:
    """Check the run before it starts; returns ``(dt, planned steps)`` (CLIError naming the option).

    Steps, as :func:`analysis.angles.hyperbolicity_angles` takes them: the transient once, and
    the forward transient, T and the backward transient twice (the forward pass, then the
    backward pass recomputes each segment from its checkpoint).
    """
    dt, dt_words = resolve_dt(system, args.dt)
    T = check_time(args.T, "--T", positive=True)
    transient = check_time(args.transient, "--transient")
    ft = min(0.1 * T, 100.0) if args.forward_transient is None else args.forward_transient
    bt = min(0.1 * T, 100.0) if args.backward_transient is None else args.backward_transient
    ft = check_time(ft, "--forward-transient")
    bt = check_time(bt, "--backward-transient")
    if args.every is None:  # 10 steps, or the system's shortest QR interval (the twin: 0.1)
        args.every = max(10, round(getattr(system, "ortho_time", 0.0) / dt))
    tau = dt * args.every
    if not T / tau >= 0.5:  # (no round(): T / tau may overflow to inf)
        raise CLIError(f"--T {T:g} is shorter than one interval {dt_words} x --every {args.every} = "
                       f"{tau:.3g}: no angle would be recorded; lengthen --T or lower --every/--dt")
    steps = run_steps(args, system, dt, dt_words, [
        ("--transient", transient, 1), ("--forward-transient", ft, 2), ("--T", T, 2),
        ("--backward-transient", bt, 2)])
    return dt, steps


def register(p: argparse.ArgumentParser) -> None:
    """Add the options of ``linkage angles`` to parser ``p``."""
    p.formatter_class = argparse.RawDescriptionHelpFormatter
    add_system_options(p)
    add_run_options(p, dt=None, T=1000.0, transient=100.0)
    g = p.add_argument_group("angles")
    g.add_argument("--every", type=positive_int, default=None,
                   help="steps between angles (one tangent-map interval) (default: 10, or the "
                        "system's shortest QR interval: the twin's 0.1 time units)")
    g.add_argument("--forward-transient", type=finite_float, default=None,
                   help="alignment time of the forward vector (default: min(0.1 T, 100))")
    g.add_argument("--backward-transient", type=finite_float, default=None,
                   help="alignment time of the adjoint vector at the end (default: min(0.1 T, 100))")
    g.add_argument("--checkpoint", type=positive_int, default=None,
                   help="intervals per recomputed segment (default: memory-optimal ~ sqrt of the count)")
    g.add_argument("--full-space", action="store_true",
                   help="angles in the whole state space instead of the physical tangent space")
    g.add_argument("--bins", type=int_in(1, 100_000), default=100,
                   help="histogram bins on [0, pi/2], 1..100000 (default: 100)")
    add_plot_option(g, "draw the histogram of phi")


def run(args: argparse.Namespace) -> int:
    """Run ``linkage angles``; returns the exit status."""
    from analysis.angles import hyperbolicity_angles
    from linkage import figures

    refuse_without_tangent(args.system, "linkage angles")
    check_output_file(args.plot, "--plot", suffixes=FIGURE_SUFFIXES)
    system = make_system_from_args(args)
    dt, steps = plan(args, system)
    bar = progress_bar(0, "angles", args, unit="interval", steps=steps)
    progress = progress_callback(bar)

    try:
        res = hyperbolicity_angles(system, dt=dt, T=args.T, every=args.every, transient=args.transient,
                                   forward_transient=args.forward_transient,
                                   backward_transient=args.backward_transient,
                                   physical=not args.full_space, checkpoint=args.checkpoint,
                                   seed=args.seed, progress=progress)
    finally:
        bar.close()
    out = res.summary()
    if ALIGN_EFOLDS_MIN > out["alignment_efolds"] and res.lambda1_forward > 0:
        print(f"warning: the vectors aligned for only {out['alignment_efolds']:.1f} e-folds "
              f"(lambda1 {res.lambda1_forward:.3g} x {min(res.forward_transient, res.backward_transient):g} "
              f"time units); the angles near the ends are not converged and the smallest may come "
              f"out too small: give --forward-transient and --backward-transient of at least "
              f"{ALIGN_EFOLDS_MIN / res.lambda1_forward:.0f}", file=sys.stderr)
    dens, edges = res.histogram(args.bins)
    out["histogram"] = {"density": dens, "edges": edges}
    if args.plot:
        figures.angle_histogram(res, args.plot, args.bins)
        out["plot"] = str(args.plot)
    emit(out, args)
    return 0
