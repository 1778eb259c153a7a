"""Options spelled the same in every subcommand, their checks, JSON output, and progress bars.

Every option that more than one subcommand takes is defined here, once, by one function per
group: the system (:func:`add_system_options`, built from :func:`add_torque_option` and
:func:`add_parameter_option`), the run (:func:`add_run_options`, :func:`add_max_steps_option`),
the output (:func:`add_output_options`, :func:`add_plot_option`), the Dask cluster
(:func:`add_cluster_options`) and resuming (:func:`add_fresh_option`). Their values are parsed by
checked types (:func:`finite_float`, :func:`positive_int`, :func:`int_in`, ...), so a bad value
is refused by argparse with the option's name.

The checks every subcommand shares live here, once: the step budget (``--max-steps``,
:func:`check_steps`, :func:`run_steps`), the time step (:func:`resolve_dt`), durations
(:func:`check_time`), output paths (:func:`check_output_file`, :func:`check_output_folder`) and
MuJoCo's warnings (:func:`mujoco_warnings`). They run before any computation, so bad input ends
in one line on stderr and exit status 2 with nothing written.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any

from linkage.catalog import LAWS, PARAMETERS, REGULARIZERS, SYSTEMS, TORQUES
from linkage.jsonutil import jsonable
from linkage.outputs import (  # noqa: F401  (the CLI's modules import them from here)
    FIGURE_SUFFIXES,
    OutputPathError,
    atomic_path,
    check_output_file,
    check_output_folder,
    steps_text,
)
from linkage.twin.mjlog import capture_mujoco_warnings, mujoco_warnings  # noqa: F401


def finite_float(text: str) -> float:
    """Argparse type: a finite float, with an error message that names the value."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"{text!r} is not finite")
    return v


def positive_int(text: str) -> int:
    """Argparse type: an int >= 1."""
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"{text!r} must be >= 1")
    return v


def int_in(lo: int, hi: int | None = None, what: str = ""):
    """Argparse type: an integer in ``[lo, hi]`` (``hi`` None: no upper bound)."""
    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
        if v < lo or (hi is not None and v > hi):
            raise argparse.ArgumentTypeError(
                f"{text!r} must be >= {lo}{what}" if hi is None else f"{text!r} is outside {lo}..{hi}{what}")
        return v

    parse.__name__ = "integer"
    return parse


def seed_type(text: str) -> int:
    """Argparse type of ``--seed``: an integer >= 0."""
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer; give an integer >= 0") from None
    if v < 0:
        raise argparse.ArgumentTypeError(f"{text!r} is negative; give an integer >= 0")
    return v


def count_type(text: str) -> int:
    """Argparse type of a count that may be written as a float, e.g. ``1e9``: an integer >= 1."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number; give e.g. 1e9") from None
    if not (math.isfinite(v) and v >= 1 and v == int(v)):
        raise argparse.ArgumentTypeError(f"{text!r} must be a whole number >= 1, e.g. 1e9")
    return int(v)


def float_in(lo: float, hi: float, what: str = ""):
    """Argparse type: a finite float in ``[lo, hi]``."""
    def parse(text: str) -> float:
        v = finite_float(text)
        if not lo <= v <= hi:
            raise argparse.ArgumentTypeError(f"{text!r} is outside {lo:g}..{hi:g}{what}")
        return v

    parse.__name__ = "number"
    return parse


#: Default of ``--max-steps``: the most integration steps one run may take unless raised. At
#: about 1e6 steps/s (hinge), 4e5 (exact, circuit) and 3e4 engine steps/s (the twin) on one core,
#: 1e8 steps is minutes to an hour; every run the documentation describes takes far fewer.
DEFAULT_MAX_STEPS = 100_000_000


def add_max_steps_option(p: argparse.ArgumentParser | argparse._ArgumentGroup) -> None:
    """Add ``--max-steps N`` (default :data:`DEFAULT_MAX_STEPS`) to ``p``."""
    p.add_argument("--max-steps", dest="max_steps", type=count_type, default=DEFAULT_MAX_STEPS,
                   metavar="N",
                   help="refuse a run that would take more than N integration steps (engine steps "
                        "for the twin; per point for a sweep) (default: %(default).0e)")


def torque_help(laws: tuple[str, ...] = TORQUES) -> str:
    """``none, energy = law (15), self = law (18)``: the laws ``laws`` with their labels."""
    return ", ".join(n if n == "none" else f"{n} = {LAWS[n].label}" for n in laws)


def add_torque_option(g, *, laws: tuple[str, ...] = TORQUES, default: str | None = None,
                      default_text: str = "the system's own") -> None:
    """Add ``--torque LAW`` (one of ``laws``, from linkage.catalog) to parser or group ``g``."""
    g.add_argument("--torque", choices=laws, default=default,
                   help=f"torque law: {torque_help(laws)} (default: {default_text})")


def add_parameter_option(g, name: str, *, default: float | None = None,
                         default_text: str = "the system's own") -> None:
    """Add the option of the physical parameter ``name`` of linkage.catalog (``--mu``, ...), a finite float."""
    prm = PARAMETERS[name]
    g.add_argument(prm.flag, dest=prm.name, type=finite_float, default=default,
                   help=f"{prm.help} [{prm.unit}] (default: {default_text})")


def add_system_options(p: argparse.ArgumentParser, *, default_system: str = "hinge",
                       systems: tuple[str, ...] = SYSTEMS) -> None:
    """Add ``--system``, ``--torque``, the physical parameters and ``--regularizer`` to parser ``p``."""
    g = p.add_argument_group("system")
    g.add_argument("--system", choices=systems, default=default_system,
                   help=f"which system (default: {default_system})")
    add_torque_option(g)
    for name in PARAMETERS:
        add_parameter_option(g, name)
    g.add_argument("--regularizer", choices=REGULARIZERS, default=None,
                   help="twin only: the loop closure's regulariser, MuJoCo's own (default) or calibrated "
                        "so that every closure mode has solimp's impedance (docs/twin.md)")


def add_run_options(p: argparse.ArgumentParser, *, dt: float | None = None, T: float | None = None,
                    transient: float | None = None) -> None:
    """Add ``--dt``, ``--T``, ``--transient``, ``--seed``, ``--json``, ``--quiet`` to parser ``p``."""
    g = p.add_argument_group("run")
    own = "the system's own"
    g.add_argument("--dt", type=finite_float, default=dt, help=f"time step (default: {dt or own})")
    g.add_argument("--T", type=finite_float, default=T, help=f"duration recorded, time units (default: {T})")
    g.add_argument("--transient", type=finite_float, default=transient,
                   help=f"time discarded first (default: {transient})")
    g.add_argument("--seed", type=seed_type, default=0, help="seed of the initial state, an integer "
                   ">= 0 (default: 0)")
    add_max_steps_option(g)
    add_output_options(p)


def add_output_options(p: argparse.ArgumentParser) -> None:
    """Add ``--json`` and ``--quiet``."""
    p.add_argument("--json", action="store_true", help="print exactly one JSON object on stdout")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")


def add_plot_option(g, what: str, *, flag: str = "--plot", dest: str | None = None, type=None) -> None:
    """Add ``--plot FILE.png`` (or ``flag``): a figure file (.png, .svg or .pdf) drawing ``what``."""
    g.add_argument(flag, dest=dest or flag.lstrip("-").replace("-", "_"), type=type, default=None,
                   metavar="FILE.png", help=f"{what} (.png, .svg or .pdf)")


def add_cluster_options(g, *, workers_default: str) -> None:
    """Add ``--scheduler ADDRESS`` and ``--workers N`` (where Dask runs; checked by :func:`check_cluster_options`)."""
    g.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="address of an existing Dask scheduler, e.g. tcp://HOST:8786 "
                        "(default: a local cluster on this machine's cores)")
    g.add_argument("--workers", type=positive_int, default=None, metavar="N",
                   help=f"worker processes of the local cluster, an integer >= 1 (default: {workers_default})")


def check_cluster_options(args: argparse.Namespace, what: str = "sweeps") -> None:
    """CLIError if both ``--workers`` and ``--scheduler`` are given (the cluster's own workers run ``what``)."""
    if getattr(args, "workers", None) is not None and getattr(args, "scheduler", None) is not None:
        raise CLIError(f"--workers sizes the local cluster only; with --scheduler the cluster's own "
                       f"workers run the {what} (drop --workers)")


def add_fresh_option(g, what: str) -> None:
    """Add ``--fresh``: discard ``what`` kept by an earlier run and compute everything again."""
    g.add_argument("--fresh", action="store_true", help=f"discard {what} and compute everything again")


def system_params(args: argparse.Namespace) -> dict[str, Any]:
    """The system keyword parameters given on the command line (only those set)."""
    out: dict[str, Any] = {}
    if getattr(args, "torque", None) is not None:
        out["torque"] = args.torque
    for name in PARAMETERS:
        v = getattr(args, name, None)
        if v is not None:
            out[name] = v
    if getattr(args, "regularizer", None) is not None:
        out["regularizer"] = args.regularizer
    return out


def make_system_from_args(args: argparse.Namespace):
    """Build the system named by ``--system`` with the parameters given.

    With ``--full-space`` (lyapunov, angles) a constrained reduced system carries its tangent
    vectors by the unprojected step (``project_tangent=False``): the whole 6-D spectrum, with the
    paper's two non-physical exponents, instead of two directions the projection annihilates
    (exponents -inf) and nothing to measure.
    """
    from linkage.catalog import CONSTRAINED_SYSTEMS
    from linkage.registry import make_system

    extra = {}
    if getattr(args, "full_space", False) and args.system in CONSTRAINED_SYSTEMS:
        extra["project_tangent"] = False
    return make_system(args.system, **system_params(args), **extra)


def refuse_without_tangent(system: str, what: str) -> None:
    """CLIError, before anything runs, if the system named ``system`` has no tangent map.

    ``what``: the tool that needs it (``"linkage angles"``). The systems of
    ``linkage.catalog.NO_TANGENT_SYSTEMS`` (the electronic twin) have none.
    """
    from linkage.catalog import NO_TANGENT_SYSTEMS

    if system in NO_TANGENT_SYSTEMS:
        raise CLIError(f"{what} needs the tangent map, which --system {system} does not have (ngspice "
                       "gives no derivatives); its largest Lyapunov exponent comes from the divergence of "
                       f"nearby runs: linkage lyapunov --system {system}")


def emit(result: dict[str, Any], args: argparse.Namespace) -> None:
    """Print ``result``: one JSON object with ``--json``, else readable ``key: value`` lines.

    The lines are those of :func:`text_lines`: nested dicts indented below their key, lists of
    numbers on one line.
    """
    data = jsonable(result)
    if getattr(args, "json", False):
        sys.stdout.write(json.dumps(data, sort_keys=False) + "\n")
    else:
        for line in text_lines(data):
            print(line)


def _scalar(v: Any) -> str:
    if v is None:
        return "none"
    if isinstance(v, float) and not isinstance(v, bool):
        return f"{v:.6g}"
    return str(v)


def text_lines(data: dict[str, Any], indent: int = 0) -> list[str]:
    """``data`` (JSON-ready) as lines for people.

    Each entry as ``key: value``; a nested dict as indented ``key: value`` lines below its key; a
    list of scalars as ``a, b, c``; a list of dicts as one ``- k=v, k=v`` line each
    (``key: (none)`` for an empty one). Floats with 6 significant digits.
    """
    pad = "  " * indent
    out: list[str] = []
    for k, v in data.items():
        if isinstance(v, dict):
            if v:
                out.append(f"{pad}{k}:")
                out += text_lines(v, indent + 1)
            else:
                out.append(f"{pad}{k}: (none)")
        elif isinstance(v, list):
            if not v:
                out.append(f"{pad}{k}: (none)")
            elif all(isinstance(x, dict) for x in v):
                out.append(f"{pad}{k}:")
                out += [f"{pad}  - " + ", ".join(f"{a}={_flat(b)}" for a, b in x.items()) for x in v]
            else:
                out.append(f"{pad}{k}: {_flat(v)}")
        else:
            out.append(f"{pad}{k}: {_scalar(v)}")
    return out


def _flat(v: Any) -> str:
    """A value on one line: lists as ``a, b`` (nested in brackets), dicts as ``k=v, k=v``."""
    if isinstance(v, dict):
        return "(" + ", ".join(f"{a}={_flat(b)}" for a, b in v.items()) + ")"
    if isinstance(v, list):
        return ", ".join(f"[{_flat(x)}]" if isinstance(x, list) else _flat(x) for x in v)
    return _scalar(v)


def progress_bar(total: int, desc: str, args: argparse.Namespace | None = None, unit: str = "it",
                 steps: float | None = None):
    """A tqdm progress bar on stderr (never stdout, so ``--json`` output stays clean).

    ``steps``: the run's planned integration steps (:func:`run_steps`), shown in the description.
    """
    from tqdm.auto import tqdm

    disable = bool(getattr(args, "quiet", False)) if args is not None else False
    if steps is not None:
        desc = f"{desc} ({steps_text(steps)} steps)"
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


# --------------------------------------------------------------------------- durations and steps

def check_time(value: float | None, option: str, *, positive: bool = False) -> float:
    """``value`` as a float if finite and > 0 (``positive``) or >= 0; else CLIError naming ``option``."""
    v = float("nan") if value is None else float(value)
    if not (math.isfinite(v) and (v > 0 if positive else v >= 0)):
        raise CLIError(f"{option} must be a finite time {'> 0' if positive else '>= 0'} (time units), "
                       f"got {value!r}")
    return v


def resolve_dt(system: Any, dt: float | None, *, fallback: float | None = 0.01) -> tuple[float, str]:
    """The step of a run and the words that name it in messages: ``(dt, "--dt 0.02")``.

    ``dt`` None takes ``system.default_dt`` (``fallback`` for a system without one; None: then
    ``--dt`` is required). A step must be finite and > 0, and for the twin a whole number of its
    engine timesteps. Raises CLIError naming ``--dt``.
    """
    name = getattr(system, "name", "?")
    if dt is None:
        auto = getattr(system, "default_dt", None)
        if auto is None:
            if fallback is None:
                raise CLIError(f"--dt is required: system {name!r} has no default step")
            auto = fallback
        auto = float(auto)
        if not (math.isfinite(auto) and auto > 0):
            raise CLIError(f"the automatic step of {name} at these parameters is {auto!r}; check "
                           "the parameters or give --dt")
        return auto, f"dt {auto:.3g} (the automatic step of {name} at these parameters)"
    dt = float(dt)
    if not (math.isfinite(dt) and dt > 0):
        raise CLIError(f"--dt must be > 0 (time units), got {dt}")
    h = getattr(system, "timestep", None)
    if h is not None:
        k = round(dt / h)
        if k < 1 or abs(k * h - dt) > 1e-9 * dt:
            raise CLIError(f"--dt {dt:g} is not a whole number of the twin's engine timesteps "
                           f"{h:g}; give --dt k*{h:g} (k = 1, 2, ...)")
    return dt, f"--dt {dt:g}"


def check_steps(args: argparse.Namespace, parts: list[tuple[str, float]], *, unit: str,
                fix: str = "") -> float:
    """The total of the planned step counts ``parts`` ((what, steps) pairs), if within --max-steps.

    Otherwise CLIError: the largest part, its count in ``unit``, the total and the limit, and how
    to fix it (``fix`` first, then raising --max-steps). Counts are floats, so a run of 1e300
    steps is counted without overflow.
    """
    limit = getattr(args, "max_steps", DEFAULT_MAX_STEPS)
    total = math.fsum(n for _w, n in parts)
    if total <= limit:
        return total
    what, n = max(parts, key=lambda p: p[1] if math.isfinite(p[1]) else math.inf)
    opt = what.split()[0]
    how = fix or f"shorten {opt}"
    raise CLIError(f"{what} is {n:.3g} {unit}, {total:.3g} in all, more than --max-steps "
                   f"{limit:.3g}; {how}, or raise --max-steps if you mean it")


def run_steps(args: argparse.Namespace, system: Any, dt: float, dt_words: str,
              durations: list[tuple[str, float, float]]) -> float:
    """Planned integration steps of a run of ``system`` at step ``dt`` (CLIError beyond --max-steps).

    ``durations``: (option, time, factor) triples, e.g. ``("--T", 100.0, 1)``: ``factor`` times
    ``time / dt`` steps each (the twin: engine steps of its timestep). ``dt_words`` as from
    :func:`resolve_dt`. Returns the total.
    """
    h = dt
    engine = getattr(system, "timestep", None)
    unit = f"steps of {dt_words}"
    if engine is not None and engine < dt:
        h = float(engine)
        unit = f"engine steps of {engine:g} ({dt_words})"
    parts = [(f"{opt} {t:g}", factor * t / h) for opt, t, factor in durations]
    worst = max(parts, key=lambda p: p[1])[0].split()[0] if parts else "--T"
    fix = f"shorten {worst}, " + ("give a larger --dt" if "automatic" in dt_words else "raise --dt")
    return check_steps(args, parts, unit=unit, fix=fix)


