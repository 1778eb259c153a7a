"""Compare the MuJoCo twin with the massive, exact and hinge models: trajectories, convergence orders, statistics with error bars and tests, softness of the loop closure.

The four columns: the twin; ``massive`` (the same rods as reduced equations: the twin's exact
counterpart, so twin against massive is the engine's own error); ``exact`` (massless rods: massive
against exact is the rods' inertia); ``hinge`` (r -> 0: exact against hinge is the pin radius).

Examples
--------
  linkage compare --torque self --mu 0.06 --nu 1.5 --json        (quick preset, minutes)
  linkage compare --torque energy --mu 0.75 --out out/cmp_e075   (figures + summary.md)
  linkage compare --paper --full --out out/compare               (the study of docs/compare.md)

Finished parts are kept in --cache (default: OUT/cache with --out, else
$XDG_CACHE_HOME/triple-linkage/compare, i.e. ~/.cache/triple-linkage/compare); run the same command
again after an interruption and only the missing parts are computed.
"""

from __future__ import annotations

import argparse
import sys

from linkage.catalog import DRIVING_LAWS, PAPER_MU, PAPER_NU
from linkage.cli.common import (
    CLIError,
    add_output_options,
    add_parameter_option,
    add_torque_option,
    check_output_folder,
    emit,
    progress_bar,
)
from linkage.jsonutil import jsonable


def default_cache_dir():
    """``$XDG_CACHE_HOME/triple-linkage/compare`` (``~/.cache/...`` when XDG_CACHE_HOME is unset)."""
    import os
    from pathlib import Path

    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "triple-linkage" / "compare"


def register(p: argparse.ArgumentParser) -> None:
    """Add the options of ``linkage compare`` to parser ``p``."""
    from linkage.compare.study import PARTS, PRESETS

    p.formatter_class = argparse.RawDescriptionHelpFormatter
    g = p.add_argument_group("parameters")
    add_torque_option(g, laws=DRIVING_LAWS, default="self", default_text="self")
    add_parameter_option(g, "mu", default_text="the paper's: " + ", ".join(
        f"{PAPER_MU[law]:g} for {law}" for law in DRIVING_LAWS))
    add_parameter_option(g, "nu", default=PAPER_NU, default_text=f"the paper's, {PAPER_NU:g}")
    g.add_argument("--paper", action="store_true",
                   help="the paper's four parameter sets (energy mu = 0.12, 0.75; self mu = 0.06, 0.39; "
                        "nu = 1.5) instead of --torque/--mu/--nu; softness sweep for the self law")
    g = p.add_argument_group("run")
    m = g.add_mutually_exclusive_group()
    m.add_argument("--quick", dest="preset", action="store_const", const="quick",
                   help="short runs, minutes on 2 cores (the default)")
    m.add_argument("--full", dest="preset", action="store_const", const="full",
                   help="the long runs of docs/compare.md (about 20 minutes of one core per parameter set)")
    m.add_argument("--preset", dest="preset", choices=tuple(PRESETS), help=argparse.SUPPRESS)
    g.add_argument("--parts", default=None,
                   help=f"comma-separated subset of {','.join(PARTS)} (default: all)")
    g.add_argument("--out", default=None, metavar="DIR",
                   help="write the figures compare_*.png and summary.md into DIR")
    g.add_argument("--cache", default=None, metavar="DIR",
                   help="keep finished parts in DIR (default: DIR/cache of --out, else "
                        "~/.cache/triple-linkage/compare)")
    g.add_argument("--no-cache", action="store_true", help="keep nothing; compute every part")
    g.add_argument("--workers", type=int, default=1, metavar="N",
                   help="with --paper: run the parameter sets in N processes (default: 1; the "
                        "engine runs of one set stay serial, so N > 4 gains nothing)")
    add_output_options(p)


def run(args: argparse.Namespace) -> int:
    """Run the comparison and print the result (one JSON object with --json)."""
    from pathlib import Path

    from linkage.compare import study
    from linkage.compare.summary import case_markdown

    preset = args.preset or "quick"
    parts = study.PARTS
    if args.parts:
        parts = tuple(x.strip() for x in args.parts.split(",") if x.strip())
        bad = sorted(set(parts) - set(study.PARTS))
        if bad:
            raise CLIError(f"--parts: unknown part(s) {', '.join(bad)}; choose from {', '.join(study.PARTS)}")
    if args.workers < 1:
        raise CLIError(f"--workers must be >= 1, got {args.workers}")
    if args.workers > 1 and not args.paper:
        raise CLIError("--workers runs the parameter sets of --paper in parallel; one set runs in one process")
    if args.no_cache and args.cache:
        raise CLIError("--cache and --no-cache exclude each other")
    if args.paper and (args.mu is not None or args.torque != "self"):
        raise CLIError("--paper runs the paper's four parameter sets; drop --torque/--mu")
    if not args.paper:
        from linkage.compare.common import check_case

        check_case(args.torque, PAPER_MU[args.torque] if args.mu is None else args.mu, args.nu)
    check_output_folder(args.out, "--out")
    cache = args.cache
    if cache is None:
        cache = str(Path(args.out) / "cache") if args.out is not None else str(default_cache_dir())
    if not args.no_cache:
        check_output_folder(cache, "--cache" if args.cache is not None else "the cache folder (--cache)")
    kw = {"cache_dir": None if args.no_cache else cache, "use_cache": not args.no_cache}
    bar = progress_bar(0, "compare", args, unit="part")
    try:
        if args.paper:
            result = study.run_paper_study(args.out, preset=preset, bar=bar, workers=args.workers, **kw)
        else:
            mu = PAPER_MU[args.torque] if args.mu is None else args.mu
            result = study.run_comparison(args.torque, mu, args.nu, args.out, preset=preset, parts=parts,
                                          bar=bar, **kw)
    finally:
        bar.close()
    result = jsonable(result, finite=False)  # numpy -> Python; NaN kept for the Markdown below
    if args.json:
        emit(result, args)
    else:
        outs = result["cases"] if args.paper else [result]
        for out in outs:
            sys.stdout.write("\n".join(case_markdown(out)) + "\n")
        for f in result.get("figures", []):
            print(f"wrote {f}")
        if result.get("summary"):
            print(f"wrote {result['summary']}")
    return 0
