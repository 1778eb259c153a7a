"""The paper study's parameter sets in parallel processes: the same numbers as one after the other, one shared cache."""

from __future__ import annotations

import math

import pytest

from linkage.compare.cache import PartCache
from linkage.compare.parallel import check_workers, run_cases
from linkage.compare.study import compact, run_case

JOBS = [("self", 0.06, 1.5, ("trajectory",)), ("energy", 0.12, 1.5, ("trajectory",))]


def _close(a, b, path=""):
    """Every number of two compact results equal within 1e-9 (relative): another process's floats."""
    if isinstance(a, dict):
        assert a.keys() == b.keys(), path
        for k in a:
            _close(a[k], b[k], f"{path}/{k}")
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            _close(x, y, f"{path}[{i}]")
    elif isinstance(a, float) and not (math.isnan(a) and math.isnan(b)):
        assert a == pytest.approx(b, rel=1e-9, abs=1e-12), path
    elif not isinstance(a, float):
        assert a == b, path


def test_parallel_cases_equal_the_serial_ones_and_share_the_cache(tmp_path):
    serial = [compact(run_case(t, mu, nu, preset="smoke", cache=PartCache(None), parts=parts))
              for t, mu, nu, parts in JOBS]
    raws, hits, misses = run_cases(JOBS, "smoke", tmp_path, workers=2)
    assert [r["case"]["torque"] for r in raws] == ["self", "energy"]  # in job order
    assert (hits, misses) == (0, 4)  # an attractor point and a trajectory per set
    for s, r in zip(serial, raws):
        _close(s["trajectory"], compact(r)["trajectory"])
    again, hits, misses = run_cases(JOBS, "smoke", tmp_path, workers=2)
    assert (hits, misses) == (4, 0) and len(again) == 2


@pytest.mark.parametrize("bad", [0, -1, 1.5, True, "2"])
def test_workers_must_be_a_positive_integer(bad):
    with pytest.raises(ValueError, match="workers must be an integer >= 1"):
        check_workers(bad)


def test_one_cache_folder_or_one_per_job(tmp_path):
    with pytest.raises(ValueError, match="one per job"):
        run_cases(JOBS, "smoke", [tmp_path], workers=2)
