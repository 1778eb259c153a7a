"""The report's comparison sets computed in parallel processes land in the caches the serial run reads."""

from __future__ import annotations

from types import SimpleNamespace

from linkage.compare import run_comparison
from linkage.report.sections.twin import _prefill_in_parallel

CASES = [("compare_self", "self", 0.06), ("compare_energy", "energy", 0.12)]


def _ctx(tmp_path, workers=None, scheduler=None):
    res = SimpleNamespace(name="tiny", compare_quick=True, compare_parts=("trajectory",))
    log: list[str] = []
    return SimpleNamespace(out=tmp_path, res=res, workers=workers, scheduler=scheduler, log=log.append), log


def test_parallel_prefill_fills_each_sets_cache(tmp_path):
    ctx, log = _ctx(tmp_path)
    _prefill_in_parallel(ctx, CASES)
    assert any("2 processes" in line for line in log) and not any("computing one after" in line for line in log)
    for key, torque, mu in CASES:
        cache = tmp_path / "compare" / key / "cache"
        res = run_comparison(torque, mu, 1.5, None, preset="smoke", parts=("trajectory",), cache_dir=cache)
        assert res["cache"]["misses"] == 0 and res["cache"]["hits"] == 2


def test_no_prefill_for_one_set_one_worker_or_a_scheduler(tmp_path):
    for ctx, cases in ((_ctx(tmp_path)[0], CASES[:1]), (_ctx(tmp_path, workers=1)[0], CASES),
                       (_ctx(tmp_path, scheduler="tcp://x:1")[0], CASES)):
        _prefill_in_parallel(ctx, cases)
    assert not (tmp_path / "compare").exists()
