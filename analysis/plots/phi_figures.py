"""Figures of the fitted φ̄ values: P against φ̄ with the fitted curve (fig. 12), the bootstrap CI
band (fig. 22), φ̄5/φ̄95 against an axis (figs 13, 15–21, 23) and the regime map over two axes."""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from ..bootstrap import bootstrap_phi, logit
from ..fit import other_dims
from ..phi_range import PHI_PHYSICAL
from .common import (
    AXIS_LABELS, DARK, LIGHT, _combo_data, _curve, _phi_window, combo_label, flags_of, full_index,
    titled)


def probability_figure(ds, fits, idx: dict | None = None):
    """Figure 12: observed P per φ̄ (with binomial standard errors), fitted curve, φ̄5/φ̄95."""
    idx = full_index(ds, idx)
    x, s, m = _combo_data(ds, idx)
    f = fits.isel(idx) if idx else fits
    fig, ax = plt.subplots(figsize=(5.5, 4))
    note = []
    if x.size:
        p = s / m
        ax.errorbar(x, p, yerr=np.sqrt(p * (1 - p) / m), fmt="o", color="k", capsize=2,
                    label=("synthetic trials" if str(ds.attrs.get("synthetic", "no")).lower()
                           == "yes" else "simulations") + " (N_j/N_t ± s.e.)")
        grid = np.linspace(min(x.min(), 0), max(x.max(), 0.36) * 1.05, 300)
        b0, b1 = float(f.beta0), float(f.beta1)
        if np.isfinite(b0) and np.isfinite(b1):
            ax.plot(grid, _curve(b0, b1, grid), "-", color=DARK,
                    label=f"log-odds fit (4.1), {str(f.method.values)}")
            for v, lab in (("phi5", "φ̄₅"), ("phi95", "φ̄₉₅")):
                if v not in f or not np.isfinite(float(f[v])):
                    continue
                flag = str(flags_of(f, v))
                if flag == "censored":
                    note.append(f"{lab} beyond {PHI_PHYSICAL[0]:g}–{PHI_PHYSICAL[1]:g} (censored)")
                    continue
                extra = " (extrapolated)" if flag == "extrapolated" else ""
                ax.axvline(float(f[v]), ls="--" if not extra else ":", color="grey", lw=0.8)
                ax.text(float(f[v]), 0.5, f" {lab}={float(f[v]):.3f}{extra}", rotation=90,
                        va="center", fontsize=8)
    if str(f.separation.values) not in ("none",):
        note.append(f"separation: {str(f.separation.values)}")
    if str(f.censored.values) != "none":
        note.append(f"censored: {str(f.censored.values)}")
    ax.set_xlabel("φ̄")
    ax.set_ylabel("P")
    ax.set_ylim(-0.05, 1.05)
    ax.set_xlim(*_phi_window(x))
    ax.legend(fontsize=7, loc="upper left")
    if note:
        ax.text(0.98, 0.02, "; ".join(note), transform=ax.transAxes, ha="right", fontsize=8,
                color="firebrick")
    titled(ax, f"P against φ̄: {combo_label(fits, idx)}", ds.attrs)
    fig.tight_layout()
    return fig


def ci_band_figure(ds, fits, idx: dict | None = None, n_boot=None, seed=None):
    """Figure 22: the fitted curve with the bootstrap 95 % CI of φ̄ at each P, bars at φ̄5/φ̄95.

    The band is recomputed with the fits' seed/settings (the same resamples as the fit when
    ``n_boot``/``seed`` are left at the fits' values).
    """
    idx = full_index(ds, idx)
    x, s, m = _combo_data(ds, idx)
    f = fits.isel(idx) if idx else fits
    n_boot = int(fits.attrs.get("n_boot", 1000)) if n_boot is None else n_boot
    fig, ax = plt.subplots(figsize=(5.5, 4))
    b0, b1 = float(f.beta0), float(f.beta1)
    Pg = np.linspace(0.01, 0.99, 99)
    if x.size and np.isfinite(b0) and np.isfinite(b1) and n_boot > 0:
        flat = int(np.ravel_multi_index([idx.get(d, 0) for d in other_dims(ds)],
                                        [ds.sizes[d] for d in other_dims(ds)])) if other_dims(ds) else 0
        sd = int(fits.attrs.get("analysis_seed", 0)) if seed is None else seed
        bt = bootstrap_phi(x, s, m, Pg, n_boot=n_boot, seed=np.random.default_rng([sd, flat]),
                           method=str(fits.attrs.get("analysis_method", "auto")),
                           ci=str(fits.attrs.get("ci_method", "percentile")))
        lo, hi = bt["lo"], bt["hi"]
        ok = np.isfinite(lo) & np.isfinite(hi)
        win = _phi_window(x)
        ax.fill_betweenx(Pg[ok], np.clip(lo[ok], *win), np.clip(hi[ok], *win), color=LIGHT,
                         alpha=0.7, label="95 % CI of φ̄ at P")
        cut_lo, cut_hi = ok & (lo < win[0]), ok & (hi > win[1])
        if cut_lo.any() or cut_hi.any():      # the band runs past the axis: mark where it is cut
            ax.plot(np.full(cut_lo.sum(), win[0]), Pg[cut_lo], "<", color=DARK, ms=3, clip_on=False,
                    label="CI cut at the axis (runs beyond the physical φ̄ range)")
            ax.plot(np.full(cut_hi.sum(), win[1]), Pg[cut_hi], ">", color=DARK, ms=3, clip_on=False,
                    label=None if cut_lo.any() else "CI cut at the axis (runs beyond the physical φ̄ range)")
        curve = (logit(Pg) - b0) / b1
        inside = (curve >= win[0]) & (curve <= win[1])
        ax.plot(curve[inside], Pg[inside], "-", color=DARK, label="log-odds fit (4.1)")
        tmin, tmax = float(x.min()), float(x.max())
        ax.axvspan(win[0], tmin, color="0.85", lw=0, label="not tested: extrapolation")
        ax.axvspan(tmax, win[1], color="0.85", lw=0)
        for v, P, lab in (("phi5", 0.05, "φ̄₅"), ("phi95", 0.95, "φ̄₉₅")):
            if v not in f or not np.isfinite(float(f[v])):
                continue
            flag = str(flags_of(f, v))
            if flag == "censored":
                ax.text(0.98, 0.03 if P < 0.5 else 0.09, f"{lab} beyond "
                        f"{PHI_PHYSICAL[0]:g}–{PHI_PHYSICAL[1]:g} (censored, not drawn)",
                        transform=ax.transAxes, ha="right", va="bottom", fontsize=7,
                        color="firebrick")
                continue
            val = float(f[v])
            ends = []
            for e in ("_lo", "_hi"):
                ev = float(f[v + e])
                if str(flags_of(f, v + e)) in ("censored", "unbounded"):
                    ev = win[0] if e == "_lo" else win[1]   # open end: the bar runs to the edge
                elif not np.isfinite(ev):
                    ev = val
                ends.append(ev)
            xerr = [[max(val - ends[0], 0)], [max(ends[1] - val, 0)]]
            measured = flag == "tested"
            ax.errorbar([val], [P], xerr=xerr, fmt="s", color="k", capsize=3,
                        mfc="k" if measured else "white",
                        label=None if measured else f"{lab} extrapolated (outside the tested φ̄)")
        p = s / m
        ax.plot(x, p, "o", color="k", mfc="none", label="N_j/N_t")
        ax.set_xlim(*win)
    else:
        ax.text(0.5, 0.5, f"no fitted curve (censored: {str(f.censored.values)})",
                transform=ax.transAxes, ha="center")
    ax.set_xlabel("φ̄")
    ax.set_ylabel("P")
    ax.legend(fontsize=7, loc="upper left")
    nt = int(f.n_trials)
    titled(ax, f"Bootstrap CI band, N = {nt} trials: {combo_label(fits, idx)}", ds.attrs)
    fig.tight_layout()
    return fig


def phi_vs_axis_figure(fits, axis: str, ymax: float | None = None):
    """Figures 13/15–21/23: φ̄5, φ̄95 against ``axis`` with CI bars and the paper's shading.

    One series per combination of the remaining dims. Light shading between φ̄5 and φ̄95
    (clogging in 5–95 % of cases), dark above φ̄95 (at least 95 %). Censored combinations: ▲ at
    the largest tested φ̄ (no clog: φ̄5 above it), ▼ at the smallest (all clogged).
    """
    c = fits.coords[axis]
    dim = c.dims[0]
    rest = [d for d in fits["phi5"].dims if d != dim]
    fig, ax = plt.subplots(figsize=(6, 4.2))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    if ymax is None:
        shown = [fits["phi_max_tested"].values.astype(float)]
        for v in ("phi5", "phi95"):
            val = fits[v].values.astype(float)
            shown.append(np.where(np.isfinite(val) & (flags_of(fits, v) != "censored"), val, np.nan))
        top = min(float(np.nanmax(np.concatenate([a.ravel() for a in shown]))),
                  PHI_PHYSICAL[1]) * 1.05
    else:
        top = ymax
    order = np.argsort(c.values)
    xs = c.values[order]
    shapes = [fits.sizes[d] for d in rest]
    labelled: set[str] = set()
    for k, ridx in enumerate(np.ndindex(*shapes) if rest else [()]):
        sel = dict(zip(rest, ridx))
        f = fits.isel(sel).isel({dim: order})
        col = colors[k % len(colors)]
        p5, p95 = f.phi5.values.astype(float), f.phi95.values.astype(float)
        lab = combo_label(fits, sel) if rest else None
        p5, p95 = np.clip(p5, 0, top), np.clip(p95, 0, top)
        ok5, ok95 = np.isfinite(p5), np.isfinite(p95)
        lo95 = np.where(ok95, p95, top)
        band_lo = np.where(ok5, p5, np.nan)
        ax.fill_between(xs, band_lo, lo95, color=LIGHT, alpha=0.35, lw=0, step=None)
        ax.fill_between(xs, np.where(ok95, p95, np.nan), top, color=DARK, alpha=0.65, lw=0)
        for v, mk, ls in (("phi5", "o", "-"), ("phi95", "s", "--")):
            val = f[v].values.astype(float)
            flag = flags_of(f, v)
            fin = np.isfinite(val) & (flag != "censored")
            ends = []
            for e, edge in (("_lo", 0.0), ("_hi", top)):
                ev = f[v + e].values.astype(float)
                open_end = np.isin(flags_of(f, v + e), ("censored", "unbounded"))
                ends.append(np.where(open_end, edge, np.where(np.isfinite(ev), ev, val)))
            err = np.vstack([np.maximum(val - ends[0], 0), np.maximum(ends[1] - val, 0)])
            meas = fin & (flag == "tested")
            name = f"{'φ̄₅' if v == 'phi5' else 'φ̄₉₅'}{' ' + lab if lab else ''}"
            ax.errorbar(xs[meas], val[meas], yerr=err[:, meas], fmt=mk + ls, color=col, capsize=3,
                        ms=5, label=name)
            ext = fin & (flag == "extrapolated")
            if ext.any():
                ax.errorbar(xs[ext], val[ext], yerr=err[:, ext], fmt=mk, color=col, capsize=3,
                            ms=6, mfc="white", label=f"{name}, extrapolated (outside the tested φ̄)")
            cz = np.isfinite(val) & (flag == "censored")
            if cz.any():
                text = f"beyond {PHI_PHYSICAL[0]:g}–{PHI_PHYSICAL[1]:g}: censored, not an estimate"
                ax.plot(xs[cz], np.clip(val[cz], 0, top), "x", color=col, ms=9, mew=2,
                        clip_on=False, label=None if text in labelled else text)
                labelled.add(text)
            fr = fin & (f.method.values.astype(str) == "firth")
            if fr.any():
                text = "separated: Firth fit (CI understated)"
                ax.plot(xs[fr], val[fr], mk, ms=9, mfc="white", mec="firebrick", mew=1.5,
                        label=None if text in labelled else text)
                labelled.add(text)
        cen = f.censored.values.astype(str)
        nc = cen == "no_clog"
        ac = cen == "all_clogged"
        for sel, yv, mk, text in ((nc, f.phi_max_tested.values, "^", "no clog up to max tested φ̄"),
                                  (ac, f.phi_min_tested.values, "v", "clogged at every tested φ̄")):
            if sel.any():
                ax.plot(xs[sel], yv[sel], mk, mfc="none", color=col, ms=8,
                        label=None if text in labelled else text)
                labelled.add(text)
    ax.set_ylim(0, top)
    ax.set_xlabel(AXIS_LABELS.get(axis, axis))
    ax.set_ylabel("φ̄")
    ax.legend(fontsize=7, loc="best")
    titled(ax, f"φ̄₅, φ̄₉₅ against {AXIS_LABELS.get(axis, axis)} (95 % CI bars; light 5–95 %, "
               f"dark > 95 %)", fits.attrs)
    fig.tight_layout()
    return fig


def regime_map_figure(fits, x_axis: str, y_axis: str, var: str = "phi5"):
    """2-D regime map: ``var`` (default φ̄5) coloured over two axes; censored cells marked.

    Other dims (if any) are taken at their first index, which the title says.
    """
    cx, cy = fits.coords[x_axis], fits.coords[y_axis]
    keep = set(cx.dims) | set(cy.dims)
    others = {d: 0 for d in fits[var].dims if d not in keep}
    f = fits.isel(others) if others else fits
    F = xr.DataArray(flags_of(f, var), dims=f[var].dims)
    X, Y, V, C, F = xr.broadcast(f[x_axis], f[y_axis], f[var], f["censored"], F)
    X, Y, V, C, F = (a.values.ravel() for a in (X, Y, V, C, F))
    F = F.astype(str)
    fig, ax = plt.subplots(figsize=(6, 4.5))
    fin = np.isfinite(V.astype(float)) & np.isin(F, ("tested", "extrapolated"))
    sc = ax.scatter(X[fin], Y[fin], c=V[fin].astype(float), s=140, marker="s", cmap="viridis")
    if fin.any():
        fig.colorbar(sc, ax=ax, label=var.replace("phi", "φ̄_"))
    ext = fin & (F == "extrapolated")
    if ext.any():
        ax.scatter(X[ext], Y[ext], marker="s", facecolors="none", edgecolors="firebrick", s=200,
                   linewidths=1.5, label="extrapolated (outside the tested φ̄)")
    cz = np.isfinite(V.astype(float)) & (F == "censored")
    if cz.any():
        ax.scatter(X[cz], Y[cz], marker="X", color="firebrick", s=100,
                   label=f"beyond {PHI_PHYSICAL[0]:g}–{PHI_PHYSICAL[1]:g} (censored)")
    fin = fin | cz
    for code, mk, lab in (("no_clog", "^", "no clog (φ̄₅ > max tested)"),
                          ("all_clogged", "v", "all clogged (φ̄₉₅ < min tested)")):
        sel = C.astype(str) == code
        if sel.any():
            ax.scatter(X[sel], Y[sel], marker=mk, facecolors="none", edgecolors="k", s=120, label=lab)
    if (~fin & (C.astype(str) == "none")).any():
        sel = ~fin & (C.astype(str) == "none")
        ax.scatter(X[sel], Y[sel], marker="x", color="grey", s=80, label="no value")
    ax.set_xlabel(AXIS_LABELS.get(x_axis, x_axis))
    ax.set_ylabel(AXIS_LABELS.get(y_axis, y_axis))
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7)
    extra = f" at {combo_label(fits, others)}" if others else ""
    titled(ax, f"Regime map of {var} over {AXIS_LABELS.get(x_axis, x_axis)} × "
               f"{AXIS_LABELS.get(y_axis, y_axis)}{extra}", fits.attrs)
    fig.tight_layout()
    return fig
