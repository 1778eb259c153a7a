"""Parameter sweeps of any system on Dask distributed: resumable, deterministic, to labelled netCDF."""

from linkage.sweep.spec import QUANTITIES, SWEEPABLE, Point, SweepSpec, parse_values, point_seed

__all__ = ["QUANTITIES", "SWEEPABLE", "Point", "SweepSpec", "parse_values", "point_seed"]
