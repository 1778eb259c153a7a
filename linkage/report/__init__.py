"""The paper's figures for the reduced equations and the MuJoCo twin side by side: ``linkage report``."""

from linkage.report.build import build_report
from linkage.report.config import FULL, QUICK, RESOLUTIONS, TINY, Resolution

__all__ = ["FULL", "QUICK", "RESOLUTIONS", "TINY", "Resolution", "build_report"]
