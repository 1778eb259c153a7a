"""``python -m linkage.twin model [--write|--check]`` regenerates or checks the shipped MJCF; ``study`` runs the defaults study."""

from __future__ import annotations

import sys


def main(argv: list[str] | None = None) -> int:
    """Dispatch to :func:`linkage.twin.builder.main` (``model``) or :func:`linkage.twin.study.main` (``study``)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] not in ("model", "study"):
        print("usage: python -m linkage.twin {model [--write | --check] | study [--steps N] [--jobs J]}",
              file=sys.stderr)
        return 2
    if argv[0] == "model":
        from linkage.twin.builder import main as run
    else:
        from linkage.twin.study import main as run
    return run(argv[1:])


if __name__ == "__main__":
    sys.exit(main())
