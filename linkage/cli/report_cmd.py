"""The paper's figures, reduced equations and MuJoCo twin side by side: PNG/SVG figures, results.json, a video and one page (index.md, index.html).

Examples
--------
  linkage report --out report                 (quick: coarse sweeps, short runs, a few minutes)
  linkage report --out report-full --full     (the real resolution; hours on 2 cores)
  linkage report --out report --only lyapunov --no-video

Interrupted? Run the same command again: finished computations are kept in DIR/.cache and
DIR/data/*.parts and are not recomputed.
"""

from __future__ import annotations

import argparse

from linkage.cli.common import (
    CLIError,
    add_cluster_options,
    add_fresh_option,
    add_output_options,
    check_cluster_options,
    check_output_folder,
    emit,
)


def parse_sections(text: str | None) -> list[str] | None:
    """The section keys of ``--only`` (comma-separated, at least one); None for None. CLIError naming --only."""
    if text is None:
        return None
    from linkage.report.sections import SECTIONS

    keys = [k for k, _ in SECTIONS]
    only = [x.strip() for x in text.split(",") if x.strip()]
    if not only:
        raise CLIError(f"--only {text!r} names no section; give e.g. --only {keys[0]}")
    unknown = sorted(set(only) - set(keys))
    if unknown:
        raise CLIError(f"--only: unknown report section(s) {', '.join(unknown)}; choose from "
                       f"{', '.join(keys)}")
    return only


def register(p: argparse.ArgumentParser) -> None:
    """Add the options of ``linkage report`` to parser ``p``."""
    from linkage.report.sections import SECTIONS

    p.formatter_class = argparse.RawDescriptionHelpFormatter
    p.add_argument("--out", required=True, metavar="DIR", help="folder of the report (created)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--quick", dest="resolution", action="store_const", const="quick",
                   help="coarse sweeps and short runs, a few minutes on 2 cores (default)")
    g.add_argument("--full", dest="resolution", action="store_const", const="full",
                   help="the real resolution (fine sweeps, long runs)")
    g.add_argument("--resolution", dest="resolution", choices=("quick", "full", "tiny"),
                   help="quick, full, or tiny (seconds; for tests)")
    p.set_defaults(resolution="quick")
    p.add_argument("--no-video", dest="video", action="store_false", help="do not render linkage.mp4")
    p.add_argument("--only", default=None, metavar="KEYS",
                   help=f"comma-separated sections to compute: {', '.join(k for k, _ in SECTIONS)}")
    add_fresh_option(p, "DIR/.cache and the stored sweep points")
    add_cluster_options(p.add_argument_group("where the sweeps run"),
                        workers_default="one in-process worker for --quick, one process per core "
                                        "for --full")
    add_output_options(p)


def run(args: argparse.Namespace) -> int:
    """Build the report; exit status 0 if every section finished (or its dependency is missing)."""
    from linkage.report.build import build_report

    only = parse_sections(args.only)
    check_cluster_options(args, "sweeps")
    check_output_folder(args.out, "--out")
    res = build_report(args.out, resolution_name=args.resolution, video=args.video,
                       progress=not args.quiet, fresh=args.fresh, workers=args.workers,
                       scheduler=args.scheduler, only=only,
                       log=(lambda _m: None) if args.quiet else None)
    status = {s["key"]: s["status"] for s in res["sections"]}
    failed = [k for k, v in status.items() if v == "failed"]
    summary = {
        "out": str(args.out), "page": f"{args.out}/index.md", "results": f"{args.out}/results.json",
        "resolution": args.resolution, "wall_s": res["wall_s"], "sections": status,
        "failed": failed,
        "rows": {it["key"]: [[r["quantity"], r["paper"], r["measured"]] for r in it["rows"]]
                 for s in res["sections"] for it in s["items"]},
    }
    if args.json:
        emit(summary, args)
    else:
        print(f"report: {args.out}/index.md ({res['wall_s']:.0f} s); sections: "
              + ", ".join(f"{k} {v}" for k, v in status.items()))
    return 1 if failed else 0
