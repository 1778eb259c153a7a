"""Options spelled the same in every subcommand, JSON output, and progress bars."""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any

import numpy as np

from linkage.registry import REGULARIZERS, SYSTEMS, TORQUES

# Parameter options shared by every subcommand: (flag, dest, type, help)
PARAM_OPTIONS = (
    ("--mu", "mu", float, "torque-law gain mu (laws (15), (18), model (21), (27), (29))"),
    ("--nu", "nu", float, "torque-law saturation nu"),
    ("--W", "W", float, "kinetic energy W of the conservative geodesic flow (8)"),
    ("--r", "r", float, "pin radius r of the linkage, in units of the disk-centre circle radius"),
    ("--R", "R", float, "rod length R (R = 1: the Schwarz surface at r -> 0)"),
    ("--rod-mass", "rod_mass", float, "mass of each rod of the twin (disk inertia is 1)"),
    ("--gamma", "gamma", float, "leak rate gamma of the circuit models (27), (29)"),
    ("--Omega", "Omega", float, "reference frequency Omega of the circuit model (27)"),
)


def finite_float(text: str) -> float:
    """argparse type: a finite float, with an error message that names the value."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"{text!r} is not finite")
    return v


def positive_int(text: str) -> int:
    """argparse type: an int >= 1."""
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"{text!r} must be >= 1")
    return v


def add_system_options(p: argparse.ArgumentParser, *, default_system: str = "hinge",
                       systems: tuple[str, ...] = SYSTEMS) -> None:
    """Add ``--system``, ``--torque`` and the physical parameters to parser ``p``."""
    g = p.add_argument_group("system")
    g.add_argument("--system", choices=systems, default=default_system,
                   help=f"which system (default: {default_system})")
    g.add_argument("--torque", choices=TORQUES, default=None,
                   help="torque law: none, energy = law (15), self = law (18) (default: the system's own)")
    for flag, dest, _typ, text in PARAM_OPTIONS:
        g.add_argument(flag, dest=dest, type=finite_float, default=None,
                       help=text + " (default: the system's own)")
    g.add_argument("--regularizer", choices=REGULARIZERS, default=None,
                   help="twin only: the loop closure's regulariser, MuJoCo's own (default) or calibrated "
                        "so that every closure mode has solimp's impedance (docs/twin.md)")


def add_run_options(p: argparse.ArgumentParser, *, dt: float | None = None, T: float | None = None,
                    transient: float | None = None) -> None:
    """Add ``--dt``, ``--T``, ``--transient``, ``--seed``, ``--json``, ``--quiet`` to parser ``p``."""
    g = p.add_argument_group("run")
    g.add_argument("--dt", type=finite_float, default=dt, help=f"time step (default: {dt or 'the system own'})")
    g.add_argument("--T", type=finite_float, default=T, help=f"duration recorded, time units (default: {T})")
    g.add_argument("--transient", type=finite_float, default=transient,
                   help=f"time discarded first (default: {transient})")
    g.add_argument("--seed", type=int, default=0, help="seed of the initial state (default: 0)")
    add_output_options(p)


def add_output_options(p: argparse.ArgumentParser) -> None:
    """Add ``--json`` and ``--quiet``."""
    p.add_argument("--json", action="store_true", help="print exactly one JSON object on stdout")
    p.add_argument("--quiet", action="store_true", help="no progress bars")


def system_params(args: argparse.Namespace) -> dict[str, Any]:
    """The system keyword parameters given on the command line (only those set)."""
    out: dict[str, Any] = {}
    if getattr(args, "torque", None) is not None:
        out["torque"] = args.torque
    for _flag, dest, _typ, _text in PARAM_OPTIONS:
        v = getattr(args, dest, None)
        if v is not None:
            out[dest] = v
    if getattr(args, "regularizer", None) is not None:
        out["regularizer"] = args.regularizer
    return out


def make_system_from_args(args: argparse.Namespace):
    """Build the system named by ``--system`` with the parameters given."""
    from linkage.registry import make_system

    return make_system(args.system, **system_params(args))


def jsonable(obj: Any) -> Any:
    """Convert numpy scalars/arrays (and nested containers) into JSON-serialisable Python; NaN -> None."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, (np.bool_, bool)):
        return bool(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    return obj


def emit(result: dict[str, Any], args: argparse.Namespace) -> None:
    """Print ``result``: one JSON object with ``--json``, else ``key: value`` lines."""
    data = jsonable(result)
    if getattr(args, "json", False):
        sys.stdout.write(json.dumps(data, sort_keys=False) + "\n")
    else:
        for k, v in data.items():
            print(f"{k}: {v}")


def progress_bar(total: int, desc: str, args: argparse.Namespace | None = None, unit: str = "it"):
    """A tqdm progress bar on stderr (never stdout, so ``--json`` output stays clean)."""
    from tqdm.auto import tqdm

    disable = bool(getattr(args, "quiet", False)) if args is not None else False
    return tqdm(total=total, desc=desc, unit=unit, file=sys.stderr, disable=disable,
                dynamic_ncols=True, leave=False)


def progress_callback(bar):
    """``progress(done, total)`` for the analysis tools' ``progress=`` argument, drawing on ``bar``."""
    def progress(done: int, total: int) -> None:
        bar.total = total
        bar.n = done
        bar.refresh()

    return progress


class CLIError(Exception):
    """An error to report on stderr as one line, exit status 2."""
