"""Plotting for the report (matplotlib Agg): each figure saved as PNG and SVG, axes labelled with units.

The paper's quantities are dimensionless (disk inertia 1, the disk centres on the unit circle,
time in the units of eq. (8); the circuit models in the dimensionless time tau of eq. (25)).
Axis labels say so: ``time t (dimensionless)``, ``angle (rad)``, ``1 / time unit``.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

TWO_PI = 2.0 * math.pi
#: Axis labels (units in brackets; "dimensionless" where the paper's quantity has no unit).
LABEL = {
    "t": "time t (dimensionless)",
    "tau": r"time $\tau$ (dimensionless, eq. (25))",
    "theta": r"$\theta_{%d}$ (rad, mod $2\pi$)",
    "theta_dot": r"$\dot\theta_i$ (rad per time unit)",
    "W": r"kinetic energy $W$ (dimensionless)",
    "mu": r"$\mu$ (dimensionless)",
    "lyap": r"Lyapunov exponents $\Lambda_k$ (1 / time unit)",
    "omega": r"angular frequency $\omega$ (rad per time unit)",
    "psd": r"power spectral density (dB, dimensionless)",
    "phi": r"angle $\varphi$ (degrees)",
    "density": "probability density (1 / degree)",
    "u1": r"$u_1$ (dimensionless)",
}
#: Resolution of the PNGs (dots per inch); :func:`configure` changes it.
DPI = 110
COLORS = ("#1f4e9c", "#c0392b", "#2e8b57", "#8e44ad", "#d35400", "#16a085", "#7f8c8d")


def configure(dpi: int) -> None:
    """Set the PNG resolution (dots per inch) of the figures drawn from now on."""
    global DPI
    if not (isinstance(dpi, int) and 20 <= dpi <= 600):
        raise ValueError(f"dpi must be an integer in 20..600, got {dpi!r}")
    DPI = dpi


def plt():
    """matplotlib.pyplot with the Agg backend (no display needed)."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as pyplot

    pyplot.rcParams.update({"figure.dpi": DPI, "savefig.dpi": DPI, "font.size": 9,
                            "axes.titlesize": 9.5, "legend.fontsize": 7.5, "svg.fonttype": "none",
                            "axes.grid": True, "grid.alpha": 0.25})
    return pyplot


def save(fig, out_dir: str | os.PathLike, stem: str) -> str:
    """Save ``fig`` as ``out_dir/stem.png`` and ``.svg``, close it; returns the PNG path's name."""
    pyplot = plt()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    for ext in ("png", "svg"):
        tmp = out_dir / f".{stem}.{os.getpid()}.{ext}"
        fig.savefig(tmp, format=ext)
        os.replace(tmp, out_dir / f"{stem}.{ext}")
    pyplot.close(fig)
    return f"{stem}.png"


def thin(n: int, m: int) -> np.ndarray:
    """Indices of at most ``m`` evenly spread rows among ``n``."""
    if n <= m:
        return np.arange(n)
    return np.linspace(0, n - 1, m).round().astype(int)


def schwarz_axes(fig, grid: tuple[int, int, int], title: str):
    """A 3-D axis (subplot ``grid`` = (nrows, ncols, index)) over the cube [0, 2 pi]^3."""
    ax = fig.add_subplot(*grid, projection="3d")
    for i, set_label in enumerate((ax.set_xlabel, ax.set_ylabel, ax.set_zlabel), start=1):
        set_label(LABEL["theta"] % i, labelpad=-2)
    ticks = [0, math.pi, TWO_PI]
    ax.set_xticks(ticks, ["0", "π", "2π"])
    ax.set_yticks(ticks, ["0", "π", "2π"])
    ax.set_zticks(ticks, ["0", "π", "2π"])
    ax.set_xlim(0, TWO_PI)
    ax.set_ylim(0, TWO_PI)
    ax.set_zlim(0, TWO_PI)
    ax.set_title(title)
    ax.view_init(elev=22, azim=-58)
    ax.tick_params(pad=-2)
    return ax


def schwarz_scatter(ax, theta: np.ndarray, color: str = COLORS[0], max_points: int = 12000) -> None:
    """Points theta (m, 3) reduced mod 2 pi on the 3-D axis ``ax`` (rasterised in the SVG)."""
    th = np.mod(np.asarray(theta)[thin(len(theta), max_points)], TWO_PI)
    ax.scatter(th[:, 0], th[:, 1], th[:, 2], s=0.3, c=color, alpha=0.55, linewidths=0,
               rasterized=True, depthshade=False)


def trajectory_figure(panels: list[tuple[str, np.ndarray]], out_dir, stem: str, suptitle: str) -> str:
    """One 3-D scatter per panel ``(title, theta (m, 3))`` in a row; returns the PNG name."""
    pyplot = plt()
    n = len(panels)
    fig = pyplot.figure(figsize=(3.6 * n, 3.6))
    for i, (title, th) in enumerate(panels):
        ax = schwarz_axes(fig, (1, n, i + 1), title)
        schwarz_scatter(ax, th, COLORS[i % len(COLORS)])
    fig.suptitle(suptitle, fontsize=10)
    fig.subplots_adjust(left=0.0, right=0.94, bottom=0.04, top=0.86, wspace=0.18)
    return save(fig, out_dir, stem)


def transient_figure(panels: list[tuple[str, np.ndarray, np.ndarray, np.ndarray]], out_dir,
                     stem: str, suptitle: str, *, W_ref: list[tuple[str, np.ndarray, np.ndarray] | None]
                     | None = None, time_label: str = "t") -> str:
    """Columns of (theta_dot_i(t) above, W(t) below): panels ``(title, t (m,), theta_dot (m, 3), W (m,))``.

    ``W_ref[i]``: an optional reference curve ``(label, t, W)`` drawn dashed in the W panel.
    """
    pyplot = plt()
    n = len(panels)
    fig, axes = pyplot.subplots(2, n, figsize=(4.6 * n, 4.6), sharex="col", squeeze=False,
                                gridspec_kw={"height_ratios": [1.6, 1]})
    for j, (title, t, thd, W) in enumerate(panels):
        a, b = axes[0, j], axes[1, j]
        for i in range(3):
            a.plot(t, thd[:, i], lw=0.7, color=COLORS[i], label=rf"$\dot\theta_{i + 1}$")
        a.set_ylabel(LABEL["theta_dot"])
        a.set_title(title)
        a.legend(loc="upper left", ncol=3, frameon=False)
        b.plot(t, W, lw=0.9, color="black", label="W")
        ref = W_ref[j] if W_ref else None
        if ref is not None:
            b.plot(ref[1], ref[2], lw=1.2, ls="--", color=COLORS[1], label=ref[0])
            b.legend(loc="lower right", frameon=False)
        b.set_ylabel(LABEL["W"])
        b.set_xlabel(LABEL[time_label])
    fig.suptitle(suptitle, fontsize=10)
    fig.tight_layout()
    return save(fig, out_dir, stem)


def spectrum_figure(panels: list[tuple[str, np.ndarray, np.ndarray]], out_dir, stem: str,
                    suptitle: str, *, omega_max: float | tuple[float, ...] | None = None) -> str:
    """Power spectra in dB versus angular frequency: panels ``(label, omega (m,), P (m,))`` overlaid.

    ``omega_max``: the upper limit of the frequency axis, or several (one subplot each).
    """
    pyplot = plt()
    limits = omega_max if isinstance(omega_max, tuple) else (omega_max,)
    fig, axes = pyplot.subplots(1, len(limits), figsize=(6.2 if len(limits) == 1 else 4.4 * len(limits), 3.6),
                                squeeze=False)
    for ax, lim in zip(axes[0], limits):
        for i, (label, om, P) in enumerate(panels):
            P = np.asarray(P, dtype=float)
            ref = P[1:].max() if P.size > 1 and P[1:].max() > 0 else 1.0
            ax.plot(om[1:], 10 * np.log10(np.maximum(P[1:], 1e-300) / ref), lw=0.8,
                    color=COLORS[i % len(COLORS)], label=label)
        if lim is not None:
            ax.set_xlim(0, lim)
        ax.set_ylim(bottom=-70, top=5)
        ax.set_xlabel(LABEL["omega"])
        ax.legend(frameon=False)
    axes[0, 0].set_ylabel("power spectral density\n(dB below its maximum)")
    fig.suptitle(suptitle, fontsize=10)
    fig.tight_layout()
    return save(fig, out_dir, stem)


def sweep_figure(curves: list[dict], out_dir, stem: str, title: str, ylabel: str,
                 *, hline: float | None = None,
                 vline: tuple[float, str] | list[tuple] | None = None,
                 ylim: tuple[float, float] | None = None, legend_below: bool = False) -> str:
    """Curves versus mu with error bars: each ``{"x", "y", "err" (optional), "label", "style"}``.

    ``vline``: a marked value of mu ``(x, label)`` or several ``(x, label, linestyle)``, each a
    vertical line named in the legend (so its label is never cut off by the axes).
    ``legend_below``: the legend under the axes instead of inside them (for busy plots).
    """
    pyplot = plt()
    fig, ax = pyplot.subplots(figsize=(5.8, 4.9 if legend_below else 4.0))
    for i, c in enumerate(curves):
        style = {"marker": "o", "ms": 3, "lw": 1.0, "color": COLORS[i % len(COLORS)], "capsize": 2}
        style.update(c.get("style", {}))
        err = c.get("err")
        ax.errorbar(np.asarray(c["x"]), np.asarray(c["y"]),
                    yerr=None if err is None else np.asarray(err), label=c["label"], **style)
    if hline is not None:
        ax.axhline(hline, color="grey", lw=0.6, ls=":")
    marks = [] if vline is None else [vline] if isinstance(vline, tuple) else list(vline)
    for k, v in enumerate(marks):
        ax.axvline(v[0], color="0.35" if k else "grey", lw=0.9, ls=v[2] if len(v) > 2 else "--", label=v[1])
    if ylim is not None:
        ax.set_ylim(*ylim)
    ax.set_xlabel(LABEL["mu"])
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    n = sum(1 for c in curves if not str(c["label"]).startswith("_")) + len(marks)
    if legend_below:
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), frameon=False, ncol=2)
    else:
        ax.legend(frameon=True, framealpha=0.85, edgecolor="none", ncol=2 if n > 4 else 1)
    fig.tight_layout()
    return save(fig, out_dir, stem)


def angle_figure(panels: list[tuple[str, np.ndarray]], out_dir, stem: str, suptitle: str,
                 *, ncols: int | None = None, bins: int = 90) -> str:
    """Histograms of the angles (panels ``(title, phi (m,) in radians)``), in degrees on [0, 90].

    The smallest angle of each panel is a dotted line named in the panel's legend, with the
    number of angles; a panel of fewer than ``5 bins`` angles gets fewer bins (at least 30).
    """
    pyplot = plt()
    n = len(panels)
    ncols = ncols or n
    nrows = math.ceil(n / ncols)
    fig, axes = pyplot.subplots(nrows, ncols, figsize=(3.1 * ncols, 2.7 * nrows), squeeze=False)
    for k, (title, phi) in enumerate(panels):
        ax = axes[k // ncols, k % ncols]
        deg = np.degrees(np.asarray(phi, dtype=float))
        # 1-degree bins; fewer for a short series (the twin's): five angles a bin on average
        nb = min(bins, max(30, deg.size // 5))
        ax.hist(deg, bins=nb, range=(0, 90), density=True, color=COLORS[k % len(COLORS)], alpha=0.85,
                label=f"{deg.size} angles")
        ax.set_xlim(0, 90)
        ax.set_title(title)
        ax.set_xlabel(LABEL["phi"] if k // ncols == nrows - 1 else "")
        if k % ncols == 0:
            ax.set_ylabel(LABEL["density"])
        if deg.size:
            ax.axvline(deg.min(), color="black", lw=0.9, ls=":", label=f"min φ = {deg.min():.1f}°")
        ax.legend(loc="upper right", frameon=False, fontsize=7, handlelength=1.4)
    for k in range(n, nrows * ncols):
        axes[k // ncols, k % ncols].axis("off")
    fig.suptitle(suptitle, fontsize=10)
    fig.tight_layout()
    return save(fig, out_dir, stem)


def waveform_figure(panels: list[tuple[str, np.ndarray, np.ndarray]], out_dir, stem: str,
                    suptitle: str) -> str:
    """Stacked u1(tau) panels ``(title, tau (m,), u1 (m,))`` with a common y range."""
    pyplot = plt()
    n = len(panels)
    fig, axes = pyplot.subplots(n, 1, figsize=(8.0, 1.7 * n + 0.6), sharex=True, squeeze=False)
    lim = max(float(np.max(np.abs(u))) for _t, _tau, u in panels) * 1.08 or 1.0
    for k, (title, tau, u) in enumerate(panels):
        ax = axes[k, 0]
        ax.plot(tau - tau[0], u, lw=0.6, color=COLORS[k % len(COLORS)])
        ax.set_ylim(-lim, lim)
        ax.set_ylabel(LABEL["u1"])
        ax.set_title(title, loc="left")
    axes[-1, 0].set_xlabel(r"time $\tau - \tau_0$ (dimensionless, after the transient)")
    fig.suptitle(suptitle, fontsize=10)
    fig.tight_layout()
    return save(fig, out_dir, stem)


def bars_figure(groups: list[tuple], out_dir, stem: str, title: str) -> str:
    """Measured (with error bars) against stated values: groups ``(label, stated, measured, err)``.

    A group may carry a fifth number, the finite-T bias b of its zero exponents: drawn as ±b
    markers beside the stated zeros (Λ2 = +b, Λ3 = −b, the linear shear of a conservative flow).
    """
    pyplot = plt()
    n = len(groups)
    fig, axes = pyplot.subplots(1, n, figsize=(3.3 * n, 3.2), squeeze=False)
    for k, (label, stated, meas, err, *extra) in enumerate(groups):
        ax = axes[0, k]
        idx = np.arange(1, len(meas) + 1)
        ax.bar(idx - 0.18, stated, width=0.36, color="#bbbbbb", label="paper")
        ax.bar(idx + 0.18, meas, width=0.36, yerr=err, color=COLORS[k % len(COLORS)], capsize=2,
               label="measured")
        ax.axhline(0, color="black", lw=0.5)
        ax.set_xticks(idx, [rf"$\Lambda_{i}$" for i in idx])
        ax.set_ylabel(LABEL["lyap"] if k == 0 else "")
        ax.set_title(label)
        if extra and extra[0] is not None and np.isfinite(extra[0]) and len(meas) >= 3:
            # an inset at the scale of the zero exponents: measured, and 0 shifted by the bias
            b = float(extra[0])
            ins = ax.inset_axes([0.62, 0.5, 0.35, 0.36])
            ins.errorbar([2, 3], meas[1:3], yerr=err[1:3], ls="none", marker="o", ms=3,
                         color=COLORS[k % len(COLORS)], capsize=2)
            ins.plot([2, 3], [b, -b], ls="none", marker="_", ms=12, mew=1.5, color="black")
            ins.axhline(0, color="black", lw=0.5)
            ins.set_xlim(1.5, 3.5)
            ins.set_xticks([2, 3], [r"$\Lambda_2$", r"$\Lambda_3$"], fontsize=7)
            ins.tick_params(labelsize=6)
            ax.plot([], [], ls="none", marker="_", ms=10, mew=1.5, color="black",
                    label=r"inset: $0 \pm \ln(1+T/t_0)/T$")
            ax.legend(frameon=False, loc="lower left", fontsize=7)
        else:
            ax.legend(frameon=False)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return save(fig, out_dir, stem)
