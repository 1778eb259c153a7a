"""``linkage report`` end to end at the tiny resolution: files, the JSON numbers, the page's figures, resuming."""

from __future__ import annotations

import contextlib
import io
import json
import math
import re

import pytest

from linkage.cli.main import main
from linkage.report import TINY, build_report

pytestmark = pytest.mark.timeout(300)


def _figures_on_page(md: str) -> list[str]:
    return re.findall(r"!\[[^\]]*\]\(([^)]+\.png)\)", md)


def test_tiny_report_end_to_end(tmp_path):
    out = tmp_path / "rep"
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = main(["report", "--out", str(out), "--resolution", "tiny", "--no-video", "--json", "--quiet"])
    summary = json.loads(buf.getvalue())            # exactly one JSON object on stdout
    assert buf.getvalue().count("\n") == 1
    assert rc == 0 and summary["failed"] == []
    for f in ("index.md", "index.html", "results.json"):
        assert (out / f).stat().st_size > 0
    res = json.loads((out / "results.json").read_text())
    assert res["complete"] and res["resolution"]["name"] == "tiny"
    st = {s["key"]: s["status"] for s in res["sections"]}
    assert st["video"] == "skipped"
    assert all(v in ("ok", "partial", "missing", "skipped") for v in st.values()), st
    for k in ("trajectories", "spectra", "transients", "energy", "lyapunov", "angles", "waveforms"):
        assert st[k] in ("ok", "partial"), (k, st[k])

    # every figure the page shows exists as PNG and SVG, and every PNG written is on the page
    md = (out / "index.md").read_text()
    shown = _figures_on_page(md)
    assert len(shown) == len(set(shown)) >= 20
    for f in shown:
        assert (out / f).exists() and (out / f).with_suffix(".svg").exists(), f
    written = {p.relative_to(out).as_posix() for p in out.rglob("*.png")}
    assert written == set(shown)
    html = (out / "index.html").read_text()
    assert all(f'src="{f}"' in html for f in shown)

    # the numbers are in the JSON, one entry per item of the page
    n = res["numbers"]
    for key in ("fig01", "fig02", "fig04", "fig06", "fig07", "fig08", "fig10", "fig11", "fig12", "fig13",
                "fig14", "fig05", "fig09", "fig20", "fig21", "fig22", "fig23", "fig24", "lyap_stated"):
        assert n.get(key), key
    assert math.isfinite(n["lyap_stated"]["geodesic"]["kappa"])
    assert len(n["lyap_stated"]["geodesic"]["exponents"]) == 4            # the physical ones
    assert n["fig07"]["hinge"]["mu"] == list(TINY.energy_mu_hinge)
    assert len(n["fig13"]["potential"]["lyapunov"][0]) == 6
    assert len(n["fig23"]["circuit"]["lyapunov"][0]) == 7
    # law (15) from small velocity follows eq. (17) exactly (to integration error)
    assert n["fig04"]["hinge"]["max_abs_dev_from_eq17"] < 1e-8
    for label, a in n["fig24"].items():
        assert 0.0 <= a["phi_min_deg"] <= 90.0 and a["n"] > 0, label
    # each page row is in the JSON too
    rows = [r for s in res["sections"] for it in s["items"] for r in it["rows"]]
    assert rows and all(r["measured"] in md.replace("\\|", "|") for r in rows)

    # recomputing one section keeps the others on the page
    again = build_report(out, resolution_name="tiny", only=["waveforms"], video=False, progress=False,
                         log=lambda m: None)
    assert [s["key"] for s in again["sections"]] == [s["key"] for s in res["sections"]]
    assert again["cache"] == {"hits": 3, "computed": 0}
    assert _figures_on_page((out / "index.md").read_text()) == shown


def test_report_resumes_from_its_cache(tmp_path):
    out = tmp_path / "rep"
    first = build_report(out, resolution_name="tiny", only=["waveforms"], video=False, progress=False,
                         log=lambda m: None)
    assert first["cache"] == {"hits": 0, "computed": 3}
    again = build_report(out, resolution_name="tiny", only=["waveforms"], video=False, progress=False,
                         log=lambda m: None)
    assert again["cache"] == {"hits": 3, "computed": 0}
    assert again["numbers"]["fig20"] == first["numbers"]["fig20"]
    fresh = build_report(out, resolution_name="tiny", only=["waveforms"], video=False, progress=False,
                         fresh=True, log=lambda m: None)
    assert fresh["cache"]["computed"] == 3 and fresh["numbers"]["fig20"] == first["numbers"]["fig20"]


def test_bad_options_are_refused(tmp_path):
    with pytest.raises(ValueError, match="unknown report section"):
        build_report(tmp_path, resolution_name="tiny", only=["nope"])
    with pytest.raises(ValueError, match="unknown report resolution"):
        build_report(tmp_path, resolution_name="huge")
    (tmp_path / "file").write_text("x")
    with pytest.raises(ValueError, match="not a folder"):
        build_report(tmp_path / "file", resolution_name="tiny")
    assert main(["report", "--out", str(tmp_path / "r"), "--only", "nope", "--quiet"]) == 2


@pytest.mark.render
def test_tiny_video_is_rendered(tmp_path):
    pytest.importorskip("mediapy")
    from linkage.render.backend import BackendError, select_backend

    try:
        select_backend()
    except BackendError as exc:
        pytest.skip(f"no OpenGL context: {exc}")
    res = build_report(tmp_path, resolution_name="tiny", only=["video"], progress=False, log=lambda m: None)
    v = res["numbers"]["video_mp4"]
    assert res["sections"][0]["status"] == "ok", res["sections"][0]
    assert (tmp_path / "linkage.mp4").stat().st_size > 0
    assert v["frames"] == round(TINY.video_seconds * TINY.video_fps)
    assert (v["width"], v["height"]) == TINY.video_size
    assert (tmp_path / "figures" / "video_frame.png").exists()
