"""The reference-case page's paired comparisons: campaigns that differ only in the scene and
share seeds (``seeds: point``) compared trial by trial — each pair's outcomes, McNemar's exact
test of the discordant pairs, the order of the pairs' times to clog with its sign test, and a
figure of each comparison's paired exit curves (:func:`paired_rows`, used by
:mod:`analysis.reference_case`)."""
from __future__ import annotations

import hashlib
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import xarray as xr

if TYPE_CHECKING:
    from .study import Study


def _subset(ds: xr.Dataset, select: dict) -> xr.Dataset:
    sel = {k: [v] for k, v in select.items()}
    for d in ds["clogged"].dims:
        if d not in ("phi", "trial") and d not in sel:
            if ds.sizes[d] != 1:
                raise ValueError(f"{ds.attrs.get('campaign_name')}: select a value of {d}")
    return ds.sel(sel) if sel else ds


def trial_outcomes(ds: xr.Dataset, select: dict) -> dict:
    """{(φ̄, seed): (outcome in words, done, clogged, D̄)} of every trial of the selected point:
    words "clog D̄ 87", "no clog (1 150 exits)", "failed", "pending"; D̄ is D̄ at the clog for a
    clogged trial and the D̄ it ended at otherwise (a censored time to clog)."""
    sub = _subset(ds, select)
    out = {}
    for phi in np.asarray(sub["phi"]).ravel():
        c = sub.sel(phi=phi)
        st = np.asarray(c["status"]).astype(str).ravel()
        seeds = np.asarray(c["seed"]).ravel()
        clogged = np.asarray(c["clogged"]).ravel()
        dclog = np.asarray(c["D_clog"], dtype=float).ravel()
        dend = np.asarray(c["D_end"], dtype=float).ravel()
        ex = np.asarray(c["ts_exits"], dtype=float).reshape(len(st), -1)
        for i, sd in enumerate(seeds):
            if st[i] == "done":
                last = np.nanmax(ex[i]) if np.isfinite(ex[i]).any() else float("nan")
                w = f"clog D̄ {dclog[i]:.0f}" if bool(clogged[i]) else f"no clog ({last:.0f} exits)"
            else:
                w = st[i]
            out[(float(phi), int(sd))] = (w, st[i] == "done", bool(clogged[i]),
                                          float(dclog[i] if clogged[i] else dend[i]))
    return out


def first_to_clog(a: tuple[bool, float], b: tuple[bool, float]) -> str | None:
    """Which of two paired trials clogged first, from (clogged, D̄) with D̄ at the clog or, not
    clogged, the D̄ reached (censored): "a", "b", or None when it cannot be told (neither clogged,
    a tie, or one clogged after the D̄ the other was stopped at)."""
    (ka, xa), (kb, xb) = a, b
    if ka and kb:
        return None if xa == xb else ("a" if xa < xb else "b")
    if ka and xa <= xb:
        return "a"
    if kb and xb <= xa:
        return "b"
    return None


def plot_pairs(pairs: list, path: Path, title: str) -> None:
    """Exit counts against D̄ of each seed done on both sides: baseline solid, variant dashed,
    one colour per seed; a clog ends its curve with a dot."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(5.6, 3.6))
    for i, (seed, a, b) in enumerate(pairs):
        col = f"C{i % 10}"
        for (x, y, clogged), ls, who in ((a, "-", "baseline"), (b, "--", "variant")):
            ok = np.isfinite(x) & np.isfinite(y)
            ax.plot(x[ok], y[ok], ls, color=col, lw=1.2, label=f"{who}, seed …{str(seed)[-4:]}")
            if clogged and ok.any():
                ax.plot(x[ok][-1], y[ok][-1], "o", color=col, ms=5)
    ax.set_xlabel("D̄")
    ax.set_ylabel("cumulative exits")
    import textwrap
    ax.set_title("\n".join(textwrap.wrap(title, 72)), fontsize=9)
    ax.legend(fontsize=7, frameon=False)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _series_of(ds: xr.Dataset, select: dict, phi: float, seed: int):
    """(D̄, exits, clogged) of the trial with ``seed`` at the point and φ̄."""
    c = _subset(ds, select).sel(phi=phi)
    seeds = np.asarray(c["seed"]).ravel()
    i = int(np.flatnonzero(seeds == seed)[0])
    x = np.asarray(c["ts_D"], dtype=float).reshape(len(seeds), -1)[i]
    y = np.asarray(c["ts_exits"], dtype=float).reshape(len(seeds), -1)[i]
    return x, y, bool(np.asarray(c["clogged"]).ravel()[i])


def figure_slug(label: str, limit: int = 60) -> str:
    """A file-name form of a comparison's label: lower-case words joined by "-"; a label longer
    than ``limit`` is cut and given 8 hex digits of its SHA-1, so two labels that differ only
    after the cut (the same comparison at two φ̄) do not share a figure."""
    slug = "".join(ch if ch.isalnum() else "-" for ch in label.lower())
    slug = "-".join(w for w in slug.split("-") if w)
    if len(slug) <= limit:
        return slug
    return slug[:limit - 9].rstrip("-") + "-" + hashlib.sha1(label.encode()).hexdigest()[:8]


def paired_rows(study: Study, ds_of, figdir: Path | None = None) -> list[str]:
    """The comparisons trial by trial where baseline and variant ran the same seed (the ablations
    use ``seeds: point``): each pair's outcomes, and over the pairs done on both sides the exact
    two-sided sign test of the discordant pairs (McNemar's exact test); with ``figdir``, a figure
    per comparison of the pairs' exit curves."""
    from scipy.stats import binomtest
    L = ["", "The same comparisons trial by trial, where both ran the same injection seed and at least "
         "one side has run it (a paired "
         "design: the same particles enter at the same places and times until the variant's physics "
         "moves them). Discordant pairs: one side clogged, the other not; the exact test asks "
         "whether they lean one way (McNemar, two-sided). Where every trial clogs, P cannot move and "
         "what a variant moves is the time to the clog: the pairs are also ordered by D̄ at the "
         "clog (a trial that did not clog counts as clogging after the D̄ it reached), with the "
         "exact sign test of that order. At a fixed D̄ stop, P is the chance of clogging by then, "
         "so a variant that clogs earlier raises P wherever P is below 1.", "",
         "| comparison | φ̄ | seed | baseline | variant |", "|---|---|---|---|---|"]
    summary, figs = [], []
    pooled: dict = {}            # pool name → [labels, pairs done, up, down, first a, first b]
    header = len(L)
    for cmp in study.comparisons:
        da, db = ds_of(cmp.a.store), ds_of(cmp.b.store)
        if da is None or db is None or "seed" not in da or "seed" not in db:
            continue
        oa, ob = trial_outcomes(da, cmp.a.select), trial_outcomes(db, cmp.b.select)
        common = sorted(set(oa) & set(ob))
        up = down = both = 0
        first = {"a": 0, "b": 0}
        ratios = []
        pairs = []
        for key in common:
            (wa, done_a, ka, xa), (wb, done_b, kb, xb) = oa[key], ob[key]
            if wa == wb == "pending":
                continue
            L.append(f"| {cmp.label} | {key[0]:g} | {key[1]} | {wa} | {wb} |")
            if done_a and done_b:
                both += 1
                up += int(kb and not ka)
                down += int(ka and not kb)
                who = first_to_clog((ka, xa), (kb, xb))
                if who is not None:
                    first[who] += 1
                if ka and kb:
                    ratios.append(xb / xa)
                pairs.append((key[1], _series_of(da, cmp.a.select, key[0], key[1]),
                              _series_of(db, cmp.b.select, key[0], key[1])))
        if pairs and figdir is not None:
            png = figdir / f"pair-{figure_slug(cmp.label)}.png"
            plot_pairs(pairs, png, cmp.label)
            figs.append(f"![Paired exit curves: {cmp.label}]({figdir.name}/{png.name})")
        if both and cmp.pool:
            acc = pooled.setdefault(cmp.pool, [[], 0, 0, 0, 0, 0])
            acc[0].append(cmp.label)
            for i, v in enumerate((both, up, down, first["a"], first["b"]), start=1):
                acc[i] += v
        if both:
            n = up + down
            p = binomtest(up, n, 0.5).pvalue if n else 1.0
            summary.append(f"- {cmp.label}: {both} pair(s) done on both sides; the variant clogged "
                           f"where the baseline did not in {up}, the reverse in {down} "
                           f"(exact sign test p = {p:.3g}).")
            m = first["a"] + first["b"]
            if m:
                pt = binomtest(first["b"], m, 0.5).pvalue
                rr = (f"; D̄ at the clog, variant ÷ baseline: "
                      f"{', '.join(f'{r:.2f}' for r in ratios)}" if ratios else "")
                summary.append(f"  Time to clog (D̄, a trial not clogged counts as clogging after "
                               f"the D̄ it reached): the variant clogged first in {first['b']} of "
                               f"{m} ordered pair(s), the baseline in {first['a']} (exact sign test "
                               f"p = {pt:.3g}){rr}.")
    if len(L) == header:
        return ["", "No comparison has a seed run on both sides yet."]
    for name, (labels, both, up, down, fa, fb) in pooled.items():
        if len(labels) < 2:
            continue
        p = binomtest(up, up + down, 0.5).pvalue if up + down else 1.0
        pt = binomtest(fb, fa + fb, 0.5).pvalue if fa + fb else 1.0
        summary.append(f"- **Pooled, {name}** ({len(labels)} comparisons: {'; '.join(labels)}): "
                       f"{both} pair(s) done on both sides; the variant clogged where the baseline "
                       f"did not in {up}, the reverse in {down} (exact sign test p = {p:.3g}); the "
                       f"variant clogged first in {fb} of {fa + fb} ordered pair(s) (exact sign "
                       f"test p = {pt:.3g}).")
    L += [""] + (summary or ["No pair is done on both sides yet."])
    if figs:
        L += ["", "*Each pair's exit count against D̄: the baseline solid, the variant dashed, one "
              "colour per seed, a dot where a trial clogged. Where the curves part is where the "
              "variant's physics took the suspension elsewhere.*"]
        for f in figs:
            L += ["", f]
    return L
