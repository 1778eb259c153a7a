r"""Parameter sweeps on Dask (local cores or a cluster): mean/std of W, Lyapunov exponents or angles versus one or two parameters, resumable, to netCDF; plots them.

Examples
--------
  linkage sweep --system hinge --torque self --nu 1.5 --param mu --values 0.02:0.6:0.02 \
      --quantity energy --out hinge_W.nc --plot hinge_W.png
  linkage sweep --plot hinge_W.png --out hinge_W.nc          (plot an existing result)
  linkage sweep ... --scheduler tcp://HOST:8786              (run on an existing cluster)

Run the same command again after an interruption: only the missing points are computed.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from linkage.cli.common import (
    FIGURE_SUFFIXES,
    CLIError,
    add_cluster_options,
    add_fresh_option,
    add_plot_option,
    add_run_options,
    add_system_options,
    check_cluster_options,
    check_output_file,
    check_output_folder,
    emit,
    int_in,
    positive_int,
    run_steps,
    system_params,
)
from linkage.sweep.spec import COMMON_SETTINGS, QUANTITIES, QUANTITY_SETTINGS, SWEEPABLE


def register(p: argparse.ArgumentParser) -> None:
    """Add the options of ``linkage sweep`` to parser ``p``."""
    p.formatter_class = argparse.RawDescriptionHelpFormatter
    add_system_options(p)
    g = p.add_argument_group("sweep")
    g.add_argument("--param", choices=SWEEPABLE, default=None, help="the swept parameter, e.g. mu")
    g.add_argument("--values", default=None,
                   help="its values: start:stop:step (stop included), a,b,c, or a mix, e.g. 0.02:0.6:0.02")
    g.add_argument("--param2", choices=SWEEPABLE, default=None, help="a second swept parameter (a grid)")
    g.add_argument("--values2", default=None, help="values of --param2, as --values")
    g.add_argument("--quantity", choices=QUANTITIES, default="energy",
                   help="energy: mean/std of W (Figs. 7, 12); lyapunov: the physical exponents "
                        "(Figs. 8, 13); angles: angle criterion statistics (default: energy)")
    g.add_argument("--out", required=True, metavar="RESULT.nc",
                   help="the netCDF result; finished points are kept in RESULT.nc.parts/")
    add_cluster_options(g, workers_default="the number of cores; 1 with --batch")
    g.add_argument("--batch", type=positive_int, default=None, metavar="K",
                   help="twin energy sweeps: step K twins per task together with mujoco.batch "
                        "(threads in C); the local cluster then has 1 worker by default")
    g.add_argument("--threads", type=int_in(0, what=" (0 = all cores)"), default=None,
                   help="threads of each mujoco.batch task (default: cores / workers; 0 = all cores)")
    add_fresh_option(g, "the finished points of an earlier run of this --out")
    add_plot_option(g, "draw the quantity versus the parameter (after the run, or from an existing --out)")
    g.add_argument("--factory", default="linkage.registry:make_system", metavar="MODULE:FUNCTION",
                   help="builds the system from (name, **params) (default: linkage.registry:make_system)")
    s = p.add_argument_group("quantity settings")
    s.add_argument("--every", type=positive_int, default=QUANTITY_SETTINGS["energy"]["every"],
                   help="energy: steps between samples of W (default: %(default)s)")
    s.add_argument("--blocks", type=positive_int, default=COMMON_SETTINGS["blocks"],
                   help="blocks (segments) of T for the error bars (default: %(default)s)")
    s.add_argument("--ortho-every", dest="ortho_every", type=positive_int,
                   default=QUANTITY_SETTINGS["lyapunov"]["ortho_every"],
                   help="lyapunov, angles: steps between QR re-orthonormalisations (default: 10, or the "
                        "system's QR interval in time: the twin's 0.1 = 100 engine steps)")
    s.add_argument("--bins", type=positive_int, default=QUANTITY_SETTINGS["angles"]["bins"],
                   help="angles: histogram bins over [0, pi/2] (default: %(default)s)")
    add_run_options(p, dt=None, T=COMMON_SETTINGS["T"],
                    transient=COMMON_SETTINGS["transient"])


def spec_from_args(args: argparse.Namespace):
    """The :class:`linkage.sweep.spec.SweepSpec` the options describe (ValueError if inconsistent)."""
    from linkage.sweep.spec import SweepSpec, parse_values

    if args.values is None:
        raise CLIError("--param needs --values, e.g. --param mu --values 0.02:0.6:0.02")
    params = [args.param]
    values = [parse_values(args.values, "--values")]
    if (args.param2 is None) != (args.values2 is None):
        raise CLIError("--param2 and --values2 go together, e.g. --param2 nu --values2 1:2:0.5")
    if args.param2 is not None:
        params.append(args.param2)
        values.append(parse_values(args.values2, "--values2"))
    names = ["dt", "T", "transient", "blocks", *QUANTITY_SETTINGS[args.quantity]]
    settings = {k: getattr(args, k) for k in names}
    return SweepSpec(system=args.system, quantity=args.quantity, params=tuple(params),
                     values=tuple(values), fixed=system_params(args), settings=settings,
                     seed=args.seed, factory=args.factory)


def plan(args: argparse.Namespace, spec: Any) -> float:
    """Check the sweep's points before any is computed; returns the most steps of one point.

    At the grid's corners (:func:`linkage.sweep.tasks.corner_points`; a step the parameters set,
    as the geodesic's and the circuit's, is smallest or largest there) each point must have
    enough samples for the error bars and at most ``--max-steps`` steps. A corner whose system
    cannot be built is skipped here (its point fails in the run with its own message, the others
    are kept); when no corner can be built, the sweep is refused before it starts.
    """
    from linkage.sweep.tasks import (
        build_system,
        check_point_settings,
        corner_points,
        resolved_settings,
        step_plan,
    )

    worst = 0.0
    corners = corner_points(spec)
    failures = []
    for params in corners:
        where = ", ".join(f"{k}={v:g}" for k, v in params.items())
        try:
            system = build_system(spec, params)
        except Exception as exc:  # any error of the system's own checks
            failures.append(f"point {where}: {exc}")
            continue
        settings = resolved_settings(spec, system)
        dt = float(settings["dt"])
        if spec.settings["dt"] is None:
            words = f"dt {dt:.3g} (the automatic step of {spec.system} at {where})"
        else:
            words = f"--dt {dt:g}"
        worst = max(worst, run_steps(args, system, dt, words, step_plan(spec.quantity, settings)))
        try:
            check_point_settings(spec.quantity, settings, system)
        except ValueError as exc:
            raise CLIError(f"point {where}: {exc}") from None
    if failures and len(failures) == len(corners):
        raise CLIError(f"no point of the grid can be built ({failures[0]}); check --param, --values "
                       "and the fixed parameters")
    return worst


def run(args: argparse.Namespace) -> int:
    """Run (or resume) the sweep and/or plot it; exit status 1 if some point failed."""
    from linkage.sweep.store import load_result, parts_dir

    check_output_file(args.plot, "--plot", suffixes=FIGURE_SUFFIXES)
    if args.param is None:
        if args.values is not None or args.param2 is not None:
            raise CLIError("--values needs --param, e.g. --param mu --values 0.02:0.6:0.02")
        if args.plot is None:
            raise CLIError("give --param and --values to run a sweep, or --plot FILE.png to plot "
                           "the existing --out")
        ds = load_result(args.out)
        _plot(ds, args.plot)
        emit({"out": args.out, "plot": args.plot, "points": int(ds["point_ok"].size),
              "points_ok": int(ds["point_ok"].sum())}, args)
        return 0

    from linkage.sweep.runner import run_sweep

    spec = spec_from_args(args)
    check_cluster_options(args, "points")
    if args.threads is not None and args.batch is None:
        raise CLIError("--threads applies to --batch runs; add --batch K")
    check_output_file(args.out, "--out", suffixes=(".nc",))
    check_output_folder(parts_dir(args.out), "--out (its folder of finished points)")
    steps = plan(args, spec)
    outcome = run_sweep(spec, args.out, scheduler=args.scheduler, workers=args.workers,
                        fresh=args.fresh, progress=not args.quiet, batch=args.batch,
                        threads=args.threads, steps=steps)
    if args.plot is not None:
        if outcome.computed or outcome.reused:
            _plot(outcome.dataset, args.plot)
        else:
            print(f"linkage sweep: no point finished, so no plot {args.plot}", file=sys.stderr)
    result: dict[str, Any] = {
        "out": str(outcome.out), "system": spec.system, "quantity": spec.quantity,
        "params": list(spec.params), "points": outcome.total, "computed": len(outcome.computed),
        "reused": len(outcome.reused), "failed": len(outcome.failed),
        "failures": [{"point": k, "error": m.splitlines()[0]} for k, m in outcome.failed.items()],
        "computed_points": outcome.computed, "wall_s": outcome.wall_s, "plot": args.plot,
    }
    emit(result, args)
    return 0 if outcome.ok else 1


def _plot(ds: Any, path: str) -> None:
    from linkage.sweep.plot import plot_result

    plot_result(ds, path)
