"""Beyond the paper: Hunt and MacKay's Anosov region mapped over the pin radius r and the rod mass m (the massive-rod linkage, no torque).

Hunt and MacKay (Nonlinearity 16, 2003) proved the geodesic flow of the triple linkage Anosov for
an open set of lengths and masses without mapping that set. Over r in [0.05, 0.5] and rod mass m
in [0, 0.3] (R = 1, disks of unit inertia, the twin's rod radius, torque ``none`` at total kinetic
energy W) two Dask sweeps of the ``massive`` system give, per point, kappa = lambda1 / sqrt(W)
(1 / (time sqrt(energy)); independent of W, the flow being a geodesic flow) with its error bar
over segments, and the angle criterion's smallest angle and 1 % quantile (radians). A point counts
as hyperbolic when its smallest angle exceeds :data:`PHI_SEPARATED` (the report's reading of the
angle histograms, linkage.report.measures.angle_verdict). Method and error bars: docs/massive.md.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from linkage import catalog
from linkage.report import figures as F
from linkage.report.page import Item, Row, Section
from linkage.report.tasks import Context, fmt, run_spec

#: The grid and run lengths of each report resolution: r and m values, T and transient of the
#: Lyapunov runs and of the angle runs (time units), segments of the error bars.
GRIDS: dict[str, dict[str, Any]] = {
    "tiny": {"r": (0.05, 0.5), "m": (0.0, 0.3), "T_lyap": 20.0, "T_angles": 10.0, "transient": 5.0,
             "blocks": 2},
    "quick": {"r": (0.05, 0.2, 0.35, 0.5), "m": (0.0, 0.15, 0.3), "T_lyap": 150.0, "T_angles": 60.0,
              "transient": 20.0, "blocks": 10},
    "full": {"r": tuple(round(0.05 + 0.05 * k, 4) for k in range(10)),
             "m": tuple(round(0.05 * k, 4) for k in range(7)), "T_lyap": 400.0, "T_angles": 200.0,
             "transient": 50.0, "blocks": 10},
}
#: Total kinetic energy of the conservative runs (catalog default; kappa does not depend on it).
W_MAP = catalog.W_DEFAULT
#: Smallest angle (radians) above which a point counts as hyperbolic: 5 degrees, as angle_verdict.
PHI_SEPARATED = math.radians(5.0)
#: The fixed keywords of the map's system.
FIXED = {"torque": "none", "W": W_MAP, "R": 1.0}


def grid_of(res_name: str) -> dict[str, Any]:
    """The grid of the report resolution ``res_name`` (the full one for an unknown name)."""
    return GRIDS.get(res_name, GRIDS["full"])


def map_sweep(ctx: Context, quantity: str, grid: dict[str, Any]):
    """One sweep of the map (``"lyapunov"`` or ``"angles"``) over (r, rod_mass), resumable: a Dataset."""
    from linkage.sweep.spec import SweepSpec

    settings: dict[str, Any] = {"transient": grid["transient"], "blocks": grid["blocks"]}
    settings["T"] = grid["T_lyap"] if quantity == "lyapunov" else grid["T_angles"]
    spec = SweepSpec("massive", quantity, ("r", "rod_mass"), (tuple(grid["r"]), tuple(grid["m"])),
                     fixed=dict(FIXED), settings=settings, seed=0)
    return run_spec(ctx, f"huntmackay_{quantity}", spec,
                      f"{len(grid['r']) * len(grid['m'])} points (r, m)")


def map_arrays(lyap, ang) -> dict[str, np.ndarray]:
    """The map's arrays (n_r, n_m) from the two sweeps' Datasets: kappa, its error, angles, point_ok."""
    ok = lyap["point_ok"].values.astype(bool) & ang["point_ok"].values.astype(bool)
    sq = math.sqrt(W_MAP)
    lam = lyap["lyapunov"].values[..., 0]
    err = lyap["lyapunov_err"].values[..., 0]
    out = {"r": lyap["r"].values.astype(float), "m": lyap["rod_mass"].values.astype(float),
           "kappa": np.where(ok, lam / sq, np.nan), "kappa_err": np.where(ok, err / sq, np.nan),
           "lambda_sum": np.where(ok, lyap["lyapunov_sum"].values, np.nan),
           "phi_min": np.where(ok, ang["phi_min"].values, np.nan),
           "phi_q01": np.where(ok, ang["phi_q01"].values, np.nan),
           "phi_q01_err": np.where(ok, ang["phi_q01_err"].values, np.nan), "ok": ok}
    out["hyperbolic"] = ok & (np.nan_to_num(out["phi_min"], nan=-1.0) > PHI_SEPARATED)
    return out


def unresolved_cells(hyp: np.ndarray, ok: np.ndarray) -> list[tuple[int, int, int, int]]:
    """Neighbouring grid points (i, j, i2, j2) of different verdicts: the boundary lies between them, unresolved."""
    out = []
    n, m = hyp.shape
    for i in range(n):
        for j in range(m):
            for i2, j2 in ((i + 1, j), (i, j + 1)):
                if i2 < n and j2 < m and ok[i, j] and ok[i2, j2] and hyp[i, j] != hyp[i2, j2]:
                    out.append((i, j, i2, j2))
    return out


def _edges(v: np.ndarray) -> np.ndarray:
    """Cell edges (k + 1,) around the increasing centres v (k,)."""
    if v.size == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])


def heat_map(a: dict[str, np.ndarray], out_dir, stem: str, title: str) -> str:
    """Two panels over (r, m): kappa = lambda1 / sqrt(W) and the smallest angle, hyperbolic points marked."""
    pyplot = F.plt()
    fig, axes = pyplot.subplots(1, 2, figsize=(10.2, 4.2))
    r, m = a["r"], a["m"]
    er, em = _edges(r), _edges(m)
    panels = ((axes[0], a["kappa"], "κ = λ1 / √W", "viridis"),
              (axes[1], np.degrees(a["phi_min"]), "smallest angle φ_min (degrees)", "magma"))
    for ax, z, lab, cmap in panels:
        pc = ax.pcolormesh(er, em, np.ma.masked_invalid(z).T, cmap=cmap, shading="flat")
        fig.colorbar(pc, ax=ax, label=lab)
        rr, mm = np.meshgrid(r, m, indexing="ij")
        hyp, ok = a["hyperbolic"], a["ok"]
        ax.plot(rr[hyp], mm[hyp], "o", ms=4, mfc="white", mec="k", mew=0.6, ls="none",
                label=f"hyperbolic: φ_min > {math.degrees(PHI_SEPARATED):g}°")
        ax.plot(rr[ok & ~hyp], mm[ok & ~hyp], "X", ms=7, mfc="white", mec="k", mew=0.6, ls="none",
                label=f"φ_min ≤ {math.degrees(PHI_SEPARATED):g}°")
        if (~ok).any():
            ax.plot(rr[~ok], mm[~ok], "s", ms=5, mfc="none", mec="red", ls="none", label="point failed")
        ax.set_xlabel("pin radius r (R = 1)")
        ax.set_ylabel("rod mass m (disk inertia 1)")
        ax.set_xlim(er[0], er[-1])
        ax.set_ylim(em[0], em[-1])
    axes[1].legend(loc="upper center", bbox_to_anchor=(-0.1, -0.16), ncol=3, frameon=False, fontsize=7.5)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return F.save(fig, out_dir, stem)


def hunt_mackay(ctx: Context) -> Section:
    """The (r, m) map of Hunt and MacKay's setting: kappa and the angle criterion of the massive-rod linkage."""
    g = grid_of(ctx.res.name)
    sec = Section("huntmackay", "Beyond the paper: Hunt and MacKay's region over (r, rod mass)",
                  f"The massive-rod linkage without torque (R = 1, W = {W_MAP:g}, disk inertia 1, rod "
                  f"radius {catalog.ROD_RADIUS_DEFAULT:g}) on a {len(g['r'])} × {len(g['m'])} grid of "
                  f"r ∈ [{min(g['r']):g}, {max(g['r']):g}] and m ∈ [{min(g['m']):g}, {max(g['m']):g}]; "
                  f"Lyapunov runs of T = {g['T_lyap']:g}, angle runs of T = {g['T_angles']:g} after "
                  f"{g['transient']:g} (Dask sweeps, docs/massive.md).")
    it = Item("huntmackay_map", "Anosov region of the triple linkage over pin radius and rod mass",
              "Not in the paper. Hunt and MacKay (Nonlinearity 16, 2003) prove the geodesic flow of the "
              "linkage Anosov for an open set of lengths and masses, without a numerical map of it.")
    lyap = map_sweep(ctx, "lyapunov", g)
    ang = map_sweep(ctx, "angles", g)
    a = map_arrays(lyap, ang)
    it.figures.append(ctx.fig(heat_map(a, ctx.fig_dir, "huntmackay_map",
                                       f"Massive-rod linkage, no torque: {len(g['r'])} × {len(g['m'])} grid "
                                       f"(resolution {ctx.res.name})")))
    cells = unresolved_cells(a["hyperbolic"], a["ok"])
    it.numbers.update({k: np.asarray(v).tolist() for k, v in a.items()})
    it.numbers.update({"grid": {k: (list(v) if isinstance(v, tuple) else v) for k, v in g.items()},
                       "W": W_MAP, "phi_separated": PHI_SEPARATED, "boundary_pairs": cells,
                       "files": [lyap.attrs.get("report_file"), ang.attrs.get("report_file")]})
    ok = a["ok"]
    i0 = (0, 0)
    it.rows.append(Row("κ at the smallest r, m = 0 (next to the geodesic flow (8))", "κ ≈ 0.70 for (8) (r → 0)",
                       fmt(a["kappa"][i0], a["kappa_err"][i0]), f"r = {a['r'][0]:g}"))
    it.rows.append(Row("κ over the grid", "—", f"{fmt(np.nanmin(a['kappa']))} … {fmt(np.nanmax(a['kappa']))}",
                       f"largest error bar {fmt(np.nanmax(a['kappa_err']))}"))
    it.rows.append(Row("|λ1 + … + λ4| (phase volume kept)", "0", fmt(np.nanmax(np.abs(a["lambda_sum"]))),
                       "largest over the grid"))
    n_h = int(a["hyperbolic"].sum())
    it.rows.append(Row(f"points with φ_min > {math.degrees(PHI_SEPARATED):g}° (hyperbolic)",
                       "an open set (Hunt–MacKay)", f"{n_h} of {int(ok.sum())}",
                       f"{int((~ok).sum())} failed; smallest φ_min {fmt(np.degrees(np.nanmin(a['phi_min'])))}°"))
    it.rows.append(Row("boundary between grid neighbours of different verdicts", "—",
                       f"{len(cells)} pairs", "the boundary is not resolved below the grid step "
                       f"(Δr = {np.min(np.diff(a['r'])) if a['r'].size > 1 else 0:g}, "
                       f"Δm = {np.min(np.diff(a['m'])) if a['m'].size > 1 else 0:g})"))
    it.text = ("κ carries the error bar of its segments; φ_min is one run's smallest angle (no error bar: a "
               "longer run can only lower it), φ_q01 (1 % quantile, with batch-means error) is in "
               "results.json. A point is marked hyperbolic where φ_min stays above 5°; where grid neighbours "
               "differ the boundary lies between them and is not resolved.")
    if not ok.all():
        it.status = "partial"
    sec.items.append(it)
    return sec
