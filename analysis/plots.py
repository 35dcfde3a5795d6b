"""Figures of a campaign and its fits (paper figures 2, 8, 9, 12, 13, 15–23).

Every function returns a ``matplotlib.figure.Figure`` (Agg backend; nothing is shown) whose
title ends with the dataset's provenance tag from :func:`provenance_tag` — "SYNTHETIC data" for
``synthetic == "yes"``, "fidelity: X (not paper)" for any fidelity other than ``paper`` and
"reduced scene" for ``reduced_scene == "yes"`` — so no figure of a synthetic, cheaper-tier or
reduced-scene campaign can pass for a paper-fidelity result.

φ̄ values are drawn as estimates only where they lie inside the tested φ̄ range
(:mod:`analysis.phi_range`): extrapolated values are open markers (labelled), values beyond the
physical 0–0.36 are crosses at the bound ("censored, not an estimate"), CI bars with an open or
censored end run to the axis edge, and φ̄ axes span the physical range, never the fit's tails.

* :func:`probability_figure` — P = N_j/N_t against φ̄ with the fitted (4.1) curve, φ̄5/φ̄95 (fig. 12).
* :func:`ci_band_figure` — bootstrap 95 % CI of φ̄ over P with error bars at φ̄5/φ̄95 (fig. 22).
* :func:`phi_vs_axis_figure` — φ̄5/φ̄95 against any axis with CI error bars, light shading for
  5–95 % and dark for > 95 % (figs 13, 15–21, 23). Censored combinations are drawn as open
  triangles at the tested bound (▲ "no clog up to here", ▼ "clogged from here on").
* :func:`regime_map_figure` — φ̄5 (or any fitted variable) over two axes.
* :func:`timeseries_figure` — exit count against time and ⟨v⟩ against D̄ of chosen trials (figs 8, 9).
* :func:`survival_figure` — P for other run lengths from the exponential time-to-clog model.
* :func:`dlvo_figure` — DLVO force profiles (fig. 2) from ``solver.dlvo.force``; an explicit
  "solver.dlvo not available" panel if that import fails.
"""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from .bootstrap import bootstrap_phi, logit  # noqa: E402
from .fit import grouped, other_dims  # noqa: E402
from .phi_range import PHI_PHYSICAL, phi_flags  # noqa: E402

__all__ = ["provenance_tag", "titled", "axes_of", "combo_label", "probability_figure",
           "ci_band_figure", "phi_vs_axis_figure", "regime_map_figure", "timeseries_figure",
           "dlvo_figure", "survival_figure", "full_index", "AXIS_LABELS"]

AXIS_LABELS = {"w_d": "w/d", "St": "St", "Ad_w": "Ad_w", "Ad_p": "Ad_p", "mu": "μ", "phi": "φ̄",
               "G": "G (Pa m⁻¹)", "A132": "A₁₃₂ (J)", "A131": "A₁₃₁ (J)", "d": "d (m)"}
LIGHT = "#9ecae1"
DARK = "#3182bd"


def provenance_tag(attrs) -> str:
    """"SYNTHETIC data; fidelity: screening (not paper); reduced scene (not the paper's)" etc.;
    "" only for real runs at the paper tier in the paper's full scene."""
    parts = []
    if str(attrs.get("synthetic", "no")).lower() == "yes":
        parts.append("SYNTHETIC data")
    fid = str(attrs.get("fidelity", "unknown"))
    if fid != "paper" and not (parts and fid == "synthetic"):
        parts.append(f"fidelity: {fid} (not paper)")
    if str(attrs.get("reduced_scene", "no")).lower() != "no":
        parts.append("reduced scene (not the paper's)")
    return "; ".join(parts)


def titled(fig_or_ax, title, attrs):
    tag = provenance_tag(attrs)
    full = f"{title}\n[{tag}]" if tag else title
    if hasattr(fig_or_ax, "suptitle"):
        fig_or_ax.suptitle(full, fontsize=10)
    else:
        fig_or_ax.set_title(full, fontsize=9)
    return full


def axes_of(fits: xr.Dataset) -> list[str]:
    """Names of the non-φ̄ axes in a fits dataset: 1-D coords on a fits dim of length > 1."""
    out = []
    for name, c in fits.coords.items():
        if c.ndim == 1 and c.dims[0] in fits.dims and fits.sizes[c.dims[0]] > 1 \
                and np.issubdtype(c.dtype, np.number) and name not in out:
            out.append(name)
    return out


def combo_label(fits: xr.Dataset, idx: dict) -> str:
    parts = []
    for name, c in fits.coords.items():
        if c.ndim == 1 and c.dims[0] in idx and np.issubdtype(c.dtype, np.number):
            parts.append(f"{AXIS_LABELS.get(name, name)}={float(c.values[idx[c.dims[0]]]):.3g}")
    return ", ".join(parts) if parts else "all trials"


def full_index(ds, idx=None) -> dict:
    """``idx`` completed with index 0 on every non-φ̄ grid dim it leaves out."""
    out = {d: 0 for d in other_dims(ds)}
    out.update(idx or {})
    return out


def _combo_data(ds, idx):
    idx = full_index(ds, idx)
    sub = ds.isel(idx) if idx else ds
    done = (sub["status"] == "done").transpose("phi", "trial").values
    clog = sub["clogged"].transpose("phi", "trial").values.astype(bool)
    return grouped(ds["phi"].values, clog, done)


def _curve(b0, b1, phis):
    return 1.0 / (1.0 + np.exp(-(b0 + b1 * phis)))


def flags_of(f, v):
    """The ``<v>_flag`` labels of a fits (sub)dataset, computed from the values for older fits."""
    if v + "_flag" in f:
        return np.asarray(f[v + "_flag"].values).astype(str)
    return phi_flags(f[v].values, f["phi_min_tested"].values, f["phi_max_tested"].values)


def _phi_window(x=()):
    """x-limits of a φ̄ axis: the physical range (and the tested values), never the fit's tails."""
    x = np.asarray(x, float)
    lo = min(PHI_PHYSICAL[0], float(np.nanmin(x))) if x.size else PHI_PHYSICAL[0]
    hi = max(PHI_PHYSICAL[1], float(np.nanmax(x))) if x.size else PHI_PHYSICAL[1]
    pad = 0.02 * (hi - lo)
    return lo - pad, hi + pad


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


def _pick_phi(ds, idx):
    x, s, m = _combo_data(ds, idx)
    if not x.size:
        return 0
    j = int(np.argmin(np.abs(s / m - 0.5)))
    return int(np.flatnonzero(ds["phi"].values == x[j])[0])


def timeseries_figure(ds, idx: dict | None = None, phi_index: int | None = None, trials=None):
    """Figures 8 and 9: ⟨v⟩ against D̄ and cumulative exits against t for chosen trials.

    Defaults: the first combination, the φ̄ whose clog fraction is nearest 0.5, the first five trials.
    """
    idx = full_index(ds, idx)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    have = all(v in ds for v in ("ts_D", "ts_t", "ts_exits", "ts_v"))
    if not have:
        for a in (a1, a2):
            a.text(0.5, 0.5, "no ts_* time series in this dataset", ha="center", transform=a.transAxes)
        titled(fig, "Time series", ds.attrs)
        return fig
    j = _pick_phi(ds, idx) if phi_index is None else phi_index
    sub = ds.isel(idx).isel(phi=j) if idx else ds.isel(phi=j)
    trials = list(range(min(5, sub.sizes["trial"]))) if trials is None else list(trials)
    for t in trials:
        tr = sub.isel(trial=t)
        lab = f"trial {t}{' (clogged)' if bool(tr.clogged) else ''}"
        a1.plot(tr.ts_D.values, tr.ts_v.values, "-", lw=1, label=lab)
        a2.plot(tr.ts_t.values, tr.ts_exits.values, "-", lw=1, label=lab)
    a1.set_xlabel("D̄")
    a1.set_ylabel("⟨v⟩ (m s⁻¹)")
    a2.set_xlabel("t (s)")
    a2.set_ylabel("particle exits")
    a1.legend(fontsize=7)
    a2.legend(fontsize=7)
    lab = combo_label(ds, idx)
    titled(fig, f"⟨v⟩ and exit count of trials at φ̄={float(ds.phi.values[j]):.3g}"
                f"{', ' + lab if idx else ''}", ds.attrs)
    fig.tight_layout()
    return fig


def survival_figure(ds, surv, idx: dict | None = None, factors=(0.5, 1.0, 2.0, 5.0)):
    """Exponential time-to-clog model: observed P at the stop against φ̄ and the model's P for
    runs of ``factors`` × the stop distance, with the constant-hazard test's p-value."""
    from .survival import predict_probability

    idx = {k: v for k, v in full_index(ds, idx).items() if k in surv.dims}
    sv = surv.isel(idx) if idx else surv
    stop = float(surv.attrs.get("stop", 1.0))
    fig, ax = plt.subplots(figsize=(5.5, 4))
    phis = sv["phi"].values
    ax.plot(phis, sv.P_stop_obs.values, "o", color="k", label="observed at the stop")
    P = predict_probability(sv, [f * stop for f in factors], use="rate")
    for k, f in enumerate(factors):
        ax.plot(phis, P.isel(run_length=k).values, "-", lw=1.2,
                label=f"exponential model, run = {f:g} × stop")
    gp = float(sv.gof_p.values)
    ok = bool(sv.exponential_ok.values)
    ax.text(0.98, 0.02, f"constant-hazard test p = {gp:.3g} "
                        f"({'not rejected' if ok else 'REJECTED or untestable'})",
            transform=ax.transAxes, ha="right", fontsize=8, color="k" if ok else "firebrick")
    ax.set_xlabel("φ̄")
    ax.set_ylabel("P(clog within run)")
    ax.set_ylim(-0.05, 1.05)
    ax.legend(fontsize=7, loc="upper left")
    titled(ax, f"Time-to-clog model ({surv.attrs.get('clock', 'D')} clock), "
               f"{combo_label(surv, idx)}", ds.attrs)
    fig.tight_layout()
    return fig


TABLE1_A132 = (2e-21, 4.5e-21, 8.4e-21, 18.7e-21)
TABLE1_A131 = (2e-21, 10e-21)


def _hamakers(ds, name, default):
    for key in (f"derived_{name}", name):
        if key in ds.variables:
            v = np.unique(np.asarray(ds[key].values, float).ravel())
            v = v[np.isfinite(v) & (v > 0)]
            if v.size:
                return tuple(v[:6]), "campaign"
    return default, "table 1"


def dlvo_figure(ds, diameter: float | None = None):
    """Figure 2: F_e(ζ) for the campaign's A131/A132 (or table 1's), close and long range."""
    try:
        from solver.dlvo import force
    except Exception as exc:  # the solver module is another engineer's; degrade visibly
        fig, ax = plt.subplots(figsize=(6, 2.5))
        ax.axis("off")
        ax.text(0.5, 0.5, f"solver.dlvo not available ({type(exc).__name__}: {exc})",
                ha="center", va="center", wrap=True)
        titled(fig, "DLVO force profiles (figure 2)", ds.attrs)
        return fig
    if diameter is None:
        diameter = 5e-6
        for key in ("derived_d_si", "d"):
            if key in ds.variables:
                v = np.asarray(ds[key].values, float).ravel()
                v = v[np.isfinite(v)]
                if v.size and 1e-7 < v[0] < 1e-3:
                    diameter = float(v[0])
                    break
    a131, src1 = _hamakers(ds, "A131", TABLE1_A131)
    a132, src2 = _hamakers(ds, "A132", TABLE1_A132)
    fig, axs = plt.subplots(2, 2, figsize=(10, 7))
    ranges = (np.linspace(0.05e-9, 3e-9, 400), np.linspace(3e-9, 100e-9, 400))
    for col, (kind, hams, src, lab) in enumerate((("pair", a131, src1, "p–p, A₁₃₁"),
                                                   ("wall", a132, src2, "p–w, A₁₃₂"))):
        for row, zeta in enumerate(ranges):
            ax = axs[row, col]
            fmin = 0.0
            for A in hams:
                F = np.asarray(force(kind, zeta, float(A), diameter), float)
                ax.plot(zeta * 1e9, F * 1e9, label=f"{A:.3g} J")
                fmin = min(fmin, float(np.min(F[zeta > 8e-9], initial=0.0)))
            if row == 1 and fmin < 0:
                # zoom on the secondary minimum, as in figure 2(c,d)
                ax.set_ylim(1.6 * fmin * 1e9, -3.0 * fmin * 1e9)
            ax.axhline(0, color="k", lw=0.5)
            ax.set_xlabel("ζ (nm)")
            ax.set_ylabel("F_e (nN)")
            ax.set_title(f"{lab} ({src}), {'close' if row == 0 else 'long'} range", fontsize=9)
            ax.legend(fontsize=7)
    titled(fig, f"DLVO force profiles F_e(ζ), d = {diameter * 1e6:.3g} µm (figure 2)", ds.attrs)
    fig.tight_layout()
    return fig
