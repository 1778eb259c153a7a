"""Point store (atomic, resumable, locked) and the assembled netCDF data set."""

from __future__ import annotations

import json

import numpy as np
import pytest

from linkage.sweep.spec import SweepSpec
from linkage.sweep.store import (
    PointStore,
    assemble,
    atomic_write_text,
    load_result,
    netcdf_engine,
    parts_dir,
    write_dataset,
)


def _spec(**kw):
    base = {"system": "hinge", "quantity": "lyapunov", "params": ("mu", "nu"),
            "values": ((0.1, 0.2, 0.3), (1.0, 1.5)), "fixed": {"torque": "self"}, "seed": 3}
    return SweepSpec(**{**base, **kw})


def _record(p, k=4):
    """A fake finished record whose numbers encode the point (so misplacement would show)."""
    mu, nu = p.params["mu"], p.params["nu"]
    exps = [mu * nu / (i + 1) - i * 0.1 for i in range(k)]
    return {"params": p.params, "seed": p.seed,
            "data": {"lyapunov": {"dims": ["exponent"], "values": exps},
                     "lyapunov_err": {"dims": ["exponent"], "values": [1e-3] * k},
                     "lyapunov_sum": {"dims": [], "values": sum(exps)}},
            "coords": {"exponent": {"dims": ["exponent"], "values": list(range(1, k + 1))}},
            "meta": {"wall_s": 0.1, "versions": {"numpy": "x"}}}


def test_atomic_write_leaves_no_temporary(tmp_path):
    f = tmp_path / "a.json"
    atomic_write_text(f, "one")
    atomic_write_text(f, "two")
    assert f.read_text() == "two"
    assert [p.name for p in tmp_path.iterdir()] == ["a.json"]


def test_save_load_roundtrip_is_exact(tmp_path):
    spec = _spec()
    pts = spec.points()
    with PointStore(tmp_path / "r.nc.parts") as store:
        store.open(spec)
        rec = _record(pts[0])
        rec["data"]["lyapunov"]["values"][0] = 0.1 + 0.2  # not representable in short decimal
        store.save(pts[0], rec)
        got = store.load(pts)
    assert list(got) == [pts[0].key]
    assert got[pts[0].key]["data"]["lyapunov"]["values"][0] == 0.1 + 0.2


def test_load_ignores_records_that_do_not_belong_to_the_point(tmp_path):
    spec = _spec()
    pts = spec.points()
    with PointStore(tmp_path / "p") as store:
        store.open(spec)
        store.save(pts[0], {**_record(pts[0]), "seed": pts[0].seed + 1})  # wrong seed
        store.path(pts[1].key).write_text("{ truncated")  # unreadable
        store.save(pts[2], _record(pts[2]))
        assert list(store.load(pts)) == [pts[2].key]


def test_store_refuses_another_sweep_unless_fresh(tmp_path):
    folder = tmp_path / "p"
    with PointStore(folder) as store:
        store.open(_spec())
        store.save(_spec().points()[0], _record(_spec().points()[0]))
    other = _spec(fixed={"torque": "energy"})
    with PointStore(folder) as store, pytest.raises(ValueError, match=r"different sweep.*torque"):
        store.open(other)
    # another grid of the same sweep is fine: its points are reusable
    wider = _spec(values=((0.1, 0.2, 0.3, 0.4), (1.0, 1.5)))
    with PointStore(folder) as store:
        store.open(wider)
        assert len(store.load(wider.points())) == 1
    with PointStore(folder) as store:
        store.open(other, fresh=True)
        assert store.load(other.points()) == {}


def test_second_writer_is_locked_out(tmp_path):
    with PointStore(tmp_path / "p"), pytest.raises(ValueError, match="another sweep"):
        PointStore(tmp_path / "p").__enter__()


def test_failures_are_recorded_and_cleared_by_success(tmp_path):
    spec = _spec()
    p = spec.points()[1]
    with PointStore(tmp_path / "p") as store:
        store.open(spec)
        store.save_failure(p, "ValueError: boom\ntraceback")
        assert store.failures(spec.points()) == {p.key: "ValueError: boom\ntraceback"}
        store.save(p, _record(p))
        assert store.failures(spec.points()) == {}


def test_assemble_places_each_point_and_marks_missing_ones():
    spec = _spec()
    pts = spec.points()
    recs = {p.key: _record(p) for p in pts if p.key != "mu=0.2,nu=1.5"}
    ds = assemble(spec, recs, {"mu=0.2,nu=1.5": "RuntimeError: diverged"})
    assert ds["lyapunov"].dims == ("mu", "nu", "exponent")
    assert ds["lyapunov"].shape == (3, 2, 4)
    for p in pts:
        sel = ds.sel(p.params)
        if p.key == "mu=0.2,nu=1.5":
            assert int(sel["point_ok"]) == 0 and np.all(np.isnan(sel["lyapunov"]))
        else:
            assert int(sel["point_ok"]) == 1
            assert sel["lyapunov"].values.tolist() == recs[p.key]["data"]["lyapunov"]["values"]
        assert int(sel["point_seed"]) == p.seed
    assert "mu=0.2,nu=1.5: RuntimeError: diverged" in ds.attrs["failed_points"]
    assert ds.attrs["fixed_torque"] == "self" and ds.attrs["setting_ortho_every"] == "none"
    assert SweepSpec.from_dict(json.loads(ds.attrs["spec"])) == spec
    assert ds["lyapunov"].attrs["ancillary_variables"] == "lyapunov_err"
    # the order records arrive in does not matter
    again = assemble(spec, dict(reversed(list(recs.items()))), {"mu=0.2,nu=1.5": "RuntimeError: diverged"})
    assert again.identical(ds)


@pytest.mark.parametrize("engine", ["scipy", "h5netcdf"])
def test_netcdf_roundtrip_is_identical(tmp_path, engine):
    if engine == "h5netcdf" and netcdf_engine() != "h5netcdf":
        pytest.skip("h5netcdf needs h5py to write (pip install 'h5netcdf[h5py]')")
    spec = _spec()
    ds = assemble(spec, {p.key: _record(p) for p in spec.points()})
    out = write_dataset(ds, tmp_path / "r.nc", engine=engine)
    back = load_result(out)
    assert back.identical(ds)
    assert [p.name for p in tmp_path.iterdir()] == ["r.nc"]


def test_result_path_is_checked(tmp_path):
    ds = assemble(_spec(), {})
    with pytest.raises(ValueError, match=r"\.nc"):
        write_dataset(ds, tmp_path / "r.zarr")
    with pytest.raises(ValueError, match="does not exist"):
        write_dataset(ds, tmp_path / "nope" / "r.nc")
    with pytest.raises(FileNotFoundError, match="linkage sweep"):
        load_result(tmp_path / "missing.nc")
    assert parts_dir(tmp_path / "r.nc").name == "r.nc.parts"
