"""The report's Hunt–MacKay section: the (r, m) map of the massive-rod linkage from two Dask sweeps."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from linkage.report.build import build_report
from linkage.report.sections import huntmackay as HM


def test_unresolved_boundary_is_every_pair_of_neighbours_with_different_verdicts():
    hyp = np.array([[True, True, False],
                    [True, False, False]])
    ok = np.ones_like(hyp)
    assert sorted(HM.unresolved_cells(hyp, ok)) == [(0, 1, 0, 2), (0, 1, 1, 1),
                                                   (1, 0, 1, 1)]
    ok[1, 1] = False                     # a failed point has no verdict: no boundary through it
    assert HM.unresolved_cells(hyp, ok) == [(0, 1, 0, 2)]


def test_the_grids_cover_hunt_and_mackays_region_and_grow_with_the_resolution():
    for g in HM.GRIDS.values():
        assert min(g["r"]) == pytest.approx(0.05) and max(g["r"]) == pytest.approx(0.5)
        assert min(g["m"]) == 0.0 and max(g["m"]) == pytest.approx(0.3)
    sizes = [len(HM.GRIDS[k]["r"]) * len(HM.GRIDS[k]["m"]) for k in ("tiny", "quick", "full")]
    assert sizes == sorted(sizes) and sizes[0] < sizes[-1]


def test_the_section_maps_kappa_and_the_massless_column_is_the_exact_model(tmp_path, monkeypatch):
    """The section runs its two sweeps, and at m = 0 kappa is the exact model's.

    A 2 x 2 grid (r = 0.1, 0.4; m = 0, 0.3), T = 20: the sweep runs, the figure is written, and
    at m = 0 kappa is that of the massless-rod ``exact`` model from the point's seed (the field is
    the same to round-off; tangent kernels differ: relative 1e-6).
    """
    grid = {"r": (0.1, 0.4), "m": (0.0, 0.3), "T_lyap": 20.0, "T_angles": 10.0, "transient": 5.0, "blocks": 2}
    monkeypatch.setitem(HM.GRIDS, "tiny", grid)
    out = tmp_path / "rep"
    build_report(out, resolution_name="tiny", only=["huntmackay"], video=False, progress=False)
    res = json.loads((out / "results.json").read_text())
    sec = {s["key"]: s for s in res["sections"]}["huntmackay"]
    assert sec["status"] == "ok", sec
    assert (out / "figures" / "huntmackay_map.png").is_file()
    n = res["numbers"]["huntmackay_map"]
    kappa = np.array(n["kappa"])
    assert kappa.shape == (2, 2) and np.all(np.isfinite(kappa)) and np.all(kappa > 0)
    assert np.all(np.array(n["phi_min"]) > 0) and np.all(np.array(n["phi_min"]) <= math.pi / 2)

    from linkage.registry import make_system
    from linkage.sweep.spec import point_seed
    from linkage.sweep.tasks import lyapunov

    for i, r in enumerate(grid["r"]):
        seed = point_seed(0, {"r": r, "rod_mass": 0.0})
        e = make_system("exact", torque="none", W=HM.W_MAP, r=r, R=1.0)
        ref = lyapunov(e, {"dt": e.default_dt, "T": 20.0, "transient": 5.0, "ortho_every": 10, "blocks": 2}, seed)
        lam = ref["data"]["lyapunov"][1][0]
        assert kappa[i, 0] == pytest.approx(lam / math.sqrt(HM.W_MAP), rel=1e-6)
