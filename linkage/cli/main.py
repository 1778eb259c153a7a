"""Entry point of the ``linkage`` command: one subcommand per module of ``linkage.cli``."""

from __future__ import annotations

import argparse
import importlib
import os
import re
import sys

from linkage import __version__
from linkage.cli.common import CLIError, mujoco_warnings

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
    "compare": ("compare_cmd", "twin versus massive, exact and hinge: trajectories, convergence orders, statistics, softness"),
    "robustness": ("robustness_cmd", "Monte Carlo of built devices under tolerances and friction: the fraction "
                   "that stays hyperbolic"),
}


#: What argparse should read as a negative number, not as an option: argparse's own pattern
#: misses exponents (``--mu -1e-3``) and the non-finite words, which the type checks then refuse
#: by name.
_NEGATIVE_NUMBER = re.compile(r"^-(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?$|^-(?:inf|infinity|nan)$", re.I)


class Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line on stderr (exit status 2), not the usage."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def _get_values(self, action: argparse.Action, arg_strings: list[str]):
        # ``--T=--`` gives argparse the bare separator as the value and it passes on an empty list
        if action.option_strings and action.nargs is None and arg_strings == ["--"]:
            self.error(f"argument {'/'.join(action.option_strings)}: expected a value, got '--'")
        return super()._get_values(action, arg_strings)

    def error(self, message: str):
        """Exit with status 2 and ``message`` as one line on stderr that points to ``--help``."""
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


class _TrackedStream:
    """A text stream that remembers whether its last write ended a line (for :func:`main`)."""

    def __init__(self, stream):
        self._stream = stream
        self.at_line_start = True

    def write(self, text: str) -> int:
        if text:
            self.at_line_start = text.endswith("\n") or (text.endswith("\r") and self.isatty())
        return self._stream.write(text)

    def isatty(self) -> bool:
        try:
            return bool(self._stream.isatty())
        except (AttributeError, ValueError):
            return False

    def __getattr__(self, name: str):
        return getattr(self._stream, name)


def _uses_mujoco(args: argparse.Namespace) -> bool:
    """Whether the command may step MuJoCo in this process (then its warnings are captured)."""
    return args.command in ("render", "compare", "report", "sweep") or getattr(args, "system", None) == "twin"


def build_parser() -> argparse.ArgumentParser:
    """The full argument parser with every subcommand registered."""
    p = Parser(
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


def _user_errors() -> tuple[type[BaseException], ...]:
    """The exceptions that mean bad input or a missing tool: one line and exit status 2.

    With the electronic twin's when it was imported (ngspice missing, a netlist it rejects, a run
    it stops; its timeouts are OSErrors), without importing it otherwise (it costs start-up time).
    """
    out: tuple[type[BaseException], ...] = (CLIError, ValueError, TypeError, OSError)
    spice = sys.modules.get("linkage.electronic.ngspice")
    if spice is not None:
        out += (spice.NgspiceNotFound, spice.NgspiceError)
    return out


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "command", None):
        parser.print_help()
        return 0
    err = _TrackedStream(sys.stderr)
    saved, sys.stderr = sys.stderr, err
    try:
        with mujoco_warnings(_uses_mujoco(args)) as warns:
            try:
                rc = int(args._run(args) or 0)
            except Exception as exc:
                if not isinstance(exc, _user_errors()) or os.environ.get("LINKAGE_DEBUG"):
                    raise
                msg = " ".join(str(exc).split()) or type(exc).__name__
                if warns:
                    more = f" and {len(warns) - 1} more" if len(warns) > 1 else ""
                    msg += f" (MuJoCo warned: {warns[0]}{more})"
                _say(err, f"linkage {args.command}: error: {msg}")
                return 2
            except KeyboardInterrupt:
                _say(err, f"linkage {args.command}: interrupted")
                return 130
            if warns:
                more = f" and {len(warns) - 1} more" if len(warns) > 1 else ""
                _say(err, f"linkage {args.command}: note: MuJoCo warned: {warns[0]}{more}")
            return rc
    finally:
        sys.stderr = saved


def _say(err: _TrackedStream, line: str) -> None:
    """Print ``line`` on stderr, on a line of its own (after a progress bar's leftovers)."""
    if not err.at_line_start:
        err.write("\n")
    err.write(line + "\n")
    err.flush()


if __name__ == "__main__":
    sys.exit(main())
