"""The report's electronic-twin section: Figs. 17, 18, 22 (d) and the Monte Carlo, or a stated skip without ngspice."""

from __future__ import annotations

import json

import numpy as np
import pytest

from linkage.electronic import INSTALL_HINT, have_ngspice
from linkage.electronic.elements import element_values, equation_parameters
from linkage.report.build import build_report


def _section(out):
    res = json.loads((out / "results.json").read_text())
    return {s["key"]: s for s in res["sections"]}["electronic"], res["numbers"]


def test_without_ngspice_the_section_is_skipped_with_the_reason(tmp_path, monkeypatch):
    monkeypatch.setenv("NGSPICE", str(tmp_path / "no-ngspice"))
    build_report(tmp_path / "rep", resolution_name="tiny", only=["electronic"], video=False, progress=False)
    sec, _ = _section(tmp_path / "rep")
    assert sec["status"] == "skipped"
    md = (tmp_path / "rep" / "index.md").read_text()
    assert INSTALL_HINT in md and "electronic_" not in md
    assert not list((tmp_path / "rep" / "figures").glob("electronic_*"))


def test_the_section_of_the_tiny_report(tiny_report):
    sec, n = _section(tiny_report.out)
    if not have_ngspice():
        assert sec["status"] == "skipped"
        pytest.skip(INSTALL_HINT)
    assert sec["status"] == "ok"
    for name in ("fig17_waveforms", "fig18_spectrum", "fig22d_theta", "G_histogram", "montecarlo"):
        assert (tiny_report.out / "figures" / f"electronic_{name}.png").exists(), name
    # from the same state at the same time, ngspice and (27) agree over the tiny run's 60 tau
    # (2e-5 over 5 tau; chaos doubles a difference every ~5 tau): the same rms of U_k to 2 %
    rs, r7 = np.array(n["fig17"]["rms_U_mV_spice"]), np.array(n["fig17"]["rms_U_mV_27"])
    assert np.all(np.abs(rs / r7 - 1) < 0.02) and np.all((rs > 1) & (rs < 20))
    # near the Schwarz surface (uniform angles: std G = 1.22), from the VCOs and the demodulator
    assert n["fig22d"]["G_std"]["spice"][0] < 0.3 and n["fig22d"]["G_demod_std"][0] < 0.3
    # the Monte Carlo's mapping through (26): trimming puts every mu_k at (30)'s mu; 1 % parts
    # spread mu over about +-0.5 (dmu/dlnR = 31.6 for each of R1, R2, R3: std 0.32)
    mu30 = equation_parameters(element_values())["mu"]
    assert n["montecarlo"]["rc5_trim"]["mu_quantiles"] == pytest.approx([mu30] * 3, abs=1e-9)
    q = n["montecarlo"]["rc1"]["mu_quantiles"]
    assert q[0] < -0.25 and q[2] > 0.4 and abs(q[1] - mu30) < 0.1
