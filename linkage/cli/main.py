"""Entry point of the ``linkage`` command: one subcommand per module of ``linkage.cli``."""

from __future__ import annotations

import argparse
import importlib
import os
import sys

from linkage import __version__
from linkage.cli.common import CLIError

# Subcommand name -> (module under linkage.cli, one-line help). Each module defines
# ``register(parser)`` (adds its options) and ``run(args) -> int``.
SUBCOMMANDS: dict[str, tuple[str, str]] = {
    "simulate": ("simulate_cmd", "one trajectory of any system: energy and constraint statistics, saved to .npz/.nc"),
    "render": ("render_cmd", "off-screen MP4 video of the MuJoCo twin (disks, rods, P0's trace, readouts)"),
    "geometry": ("geometry_cmd", "closure geometry: place the mechanism, map the valid (r, R) range"),
    "sweep": ("sweep_cmd", "parameter sweeps on Dask (local or a cluster), resumable, to netCDF; plots"),
    "report": ("report_cmd", "the paper's figures, reduced equations and twin side by side: page, JSON, video"),
    "lyapunov": ("lyapunov_cmd", "Lyapunov spectrum (Benettin/QR), physical or full space, with error bars"),
    "angles": ("angles_cmd", "angle criterion of hyperbolicity: statistics and histogram of phi"),
    "compare": ("compare_cmd", "twin versus exact and hinge: trajectories, convergence orders, statistics, softness"),
}


def build_parser() -> argparse.ArgumentParser:
    """The full argument parser with every subcommand registered."""
    p = argparse.ArgumentParser(
        prog="linkage",
        description="Triple linkage of Thurston-Weeks-MacKay-Hunt: MuJoCo twin, reduced equations "
        "and hyperbolic-chaos analysis (Kuznetsov, 'Chaos in three coupled rotators').",
    )
    p.add_argument("--version", action="version", version=f"triple-linkage {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    for name, (module, text) in SUBCOMMANDS.items():
        mod = importlib.import_module(f"linkage.cli.{module}")
        sp = sub.add_parser(name, help=text, description=(mod.__doc__ or text).strip())
        mod.register(sp)
        sp.set_defaults(_run=mod.run)
    return p


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "command", None):
        parser.print_help()
        return 0
    try:
        return int(args._run(args) or 0)
    except (CLIError, ValueError, TypeError, FileNotFoundError, PermissionError, IsADirectoryError) as exc:
        if os.environ.get("LINKAGE_DEBUG"):
            raise
        print(f"linkage {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"linkage {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
