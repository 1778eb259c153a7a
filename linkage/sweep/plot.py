"""Plots of a sweep result: the quantity versus the swept parameter with error bars, as the paper's Figs. 7, 8, 12, 13."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

# TeX labels of the swept parameters.
PARAM_LABELS = {"mu": r"$\mu$", "nu": r"$\nu$", "W": r"$W$", "r": r"$r$", "R": r"$R$",
                "rod_mass": r"$m_{\rm rod}$", "gamma": r"$\gamma$", "Omega": r"$\Omega$"}


def _curves(ds: Any) -> tuple[list[tuple[str, Any, str, dict[str, Any]]], str]:
    """The curves to draw: (variable name, selection over extra dims, label, style) and a y label."""
    q = ds.attrs.get("quantity", "")
    if q == "energy" or "W_mean" in ds:
        return ([("W_mean", {}, r"$\langle W\rangle$", {"marker": "o", "ls": "-"}),
                 ("W_std", {}, r"$\sigma_W$", {"marker": "s", "ls": "--", "mfc": "white"})],
                r"$\langle W\rangle,\ \sigma_W$")
    if q == "lyapunov" or "lyapunov" in ds:
        marks = "os^vDx+*"
        curves = [("lyapunov", {"exponent": int(e)}, rf"$\Lambda_{{{int(e)}}}$",
                   {"marker": marks[i % len(marks)], "ls": "-", "ms": 3})
                  for i, e in enumerate(ds["exponent"].values)]
        return curves, r"$\Lambda$"
    if q == "angles" or "phi_min" in ds:
        return ([("phi_min", {}, r"$\varphi_{\min}$", {"marker": "o", "ls": "-"}),
                 ("phi_q01", {}, r"$\varphi_{0.01}$", {"marker": "s", "ls": "--", "mfc": "white"}),
                 ("phi_mean", {}, r"$\langle\varphi\rangle$", {"marker": "^", "ls": ":"})],
                r"$\varphi$ (rad)")
    scalars = [v for v in ds.data_vars if not v.endswith("_err") and not v.startswith("point_")
               and ds[v].dims == ds["point_ok"].dims and ds[v].dtype.kind == "f"]
    if not scalars:
        raise ValueError(f"the result holds no variable to plot (quantity {q!r})")
    return [(v, {}, v, {"marker": "o", "ls": "-"}) for v in scalars], q


def plot_result(ds: Any, path: str | os.PathLike, *, title: str | None = None) -> Path:
    """Draw the sweep result ``ds`` to the image ``path``; returns the path.

    ``ds`` comes from :func:`linkage.sweep.store.assemble` / ``load_result``. Each variable versus
    the first swept parameter with its ``*_err`` bars; for a two-parameter sweep one colour per
    value of the second.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    if "point_ok" not in ds or not int(ds["point_ok"].sum()):
        raise ValueError("the sweep result has no finished point to plot; run the sweep first")
    if path.suffix.lower() not in (".png", ".pdf", ".svg"):
        raise ValueError(f"--plot must name a .png, .pdf or .svg file, got {str(path)!r}")
    if not path.parent.exists():
        raise ValueError(f"--plot {str(path)!r}: folder {str(path.parent)!r} does not exist")
    swept = ds.attrs.get("swept", "").split() or list(ds["point_ok"].dims)
    x_name = swept[0]
    curves, ylabel = _curves(ds)
    second = swept[1] if len(swept) > 1 else None
    groups = [None] if second is None else list(ds[second].values)
    colours = plt.cm.viridis(np.linspace(0, 0.9, len(groups))) if second else ["black"]
    fig, ax = plt.subplots(figsize=(5.0, 3.6), dpi=150)
    for g, colour in zip(groups, colours):
        sub = ds if g is None else ds.sel({second: g})
        for name, sel, label, style in curves:
            y = sub[name].sel(sel) if sel else sub[name]
            err = f"{name}_err"
            yerr = (sub[err].sel(sel) if sel else sub[err]).values if err in sub else None
            lab = label if g is None else f"{label}, {PARAM_LABELS.get(second, second)} = {g:g}"
            ax.errorbar(sub[x_name].values, y.values, yerr=yerr, color=colour, capsize=2, lw=1,
                        ms=style.get("ms", 3.5), label=lab,
                        **{k: v for k, v in style.items() if k != "ms"})
    if ds.attrs.get("quantity") == "lyapunov":
        ax.axhline(0.0, color="grey", lw=0.6, ls=":")
    ax.set_xlabel(PARAM_LABELS.get(x_name, x_name))
    ax.set_ylabel(ylabel)
    fixed = ", ".join(f"{k[6:]} = {v}" for k, v in ds.attrs.items() if k.startswith("fixed_"))
    ax.set_title(title or f"{ds.attrs.get('system', '')}: {ds.attrs.get('quantity', '')}"
                 + (f" ({fixed})" if fixed else ""), fontsize=9)
    ax.tick_params(direction="in", top=True, right=True)
    ax.legend(fontsize=7, frameon=False, ncol=2 if len(curves) * len(groups) > 4 else 1)
    missing = int((ds["point_ok"].values == 0).sum())
    if missing:
        ax.text(0.99, 0.01, f"{missing} point(s) missing", transform=ax.transAxes, ha="right",
                va="bottom", fontsize=7, color="red")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path
