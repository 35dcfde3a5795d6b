"""The clogging-regime report: one self-contained HTML file plus PNG and PDF figures beside it.

:func:`write_report` draws every figure of :mod:`analysis.plots` that the dataset supports,
writes each as ``<name>.png`` and ``<name>.pdf`` in ``out_dir``, and embeds the PNGs in
``index.html`` as base64 ``data:`` URIs, so the page opens without network access (no external
stylesheet, script, font or image). A synthetic or reduced-fidelity dataset gets a banner at the
top and the tag in every figure title.
"""
from __future__ import annotations

import base64
import html
import io
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from . import plots  # noqa: E402
from .fit import fits_to_frame, prob_name  # noqa: E402
from .phi_range import phi_text  # noqa: E402
from .state import fits_current, pending_text, require_done  # noqa: E402

__all__ = ["write_report", "choose_combinations", "derived_table", "fits_table"]

_CSS = """
body{font-family:sans-serif;max-width:1100px;margin:1em auto;padding:0 1em;color:#222}
.banner{background:#b30000;color:#fff;padding:.6em 1em;font-weight:bold;font-size:1.2em}
.fid{background:#e6a100;color:#000;padding:.4em 1em;font-weight:bold}
table{border-collapse:collapse;font-size:.8em;margin:.5em 0;display:block;max-width:100%;overflow-x:auto}
td,th{border:1px solid #bbb;padding:2px 6px;text-align:right}
figure{margin:1em 0} figcaption{font-size:.85em;color:#444}
.note{background:#fff3cd;padding:.4em 1em}
img{max-width:100%} pre{background:#f4f4f4;padding:.5em;font-size:.8em;overflow-x:auto}
"""



def budget_html(text) -> str:
    """The dataset's ``fidelity_budget`` attribute (JSON of the tier's measured error budget and
    cost, or a "not measured (why)" sentence) as a small table a reader can scan: one row per
    verification case with its measured error and units, then the step cost and projection."""
    import json
    try:
        entry = json.loads(str(text))
    except ValueError:
        return html.escape(str(text))
    if not isinstance(entry, dict):
        return html.escape(str(text))
    units = entry.get("error_units", {}) or {}
    rows = [f"<tr><td>{html.escape(str(case))}</td><td>{float(err):.3g}</td>"
            f"<td>{html.escape(str(units.get(case, '')))}</td></tr>"
            for case, err in sorted((entry.get("errors") or {}).items()) if err is not None]
    for key, label, unit in (("seconds_per_step", "cost per coupled step", "s"),
                             ("projected_trial_hours", "projected reference trial", "h")):
        if isinstance(entry.get(key), (int, float)):
            rows.append(f"<tr><td>{label}</td><td>{entry[key]:.3g}</td><td>{unit}</td></tr>")
    num = ", ".join(f"{k} {entry[k]}" for k in ("resolution", "collision", "tau", "precision") if k in entry)
    return (f"<table class='budget'><tr><th>measured at {html.escape(num)}</th><th>error / value</th>"
            "<th>units</th></tr>" + "".join(rows) + "</table>")

def choose_combinations(fits: xr.Dataset, max_combos: int = 4) -> list[dict]:
    """Up to ``max_combos`` combinations (as isel dicts), spread over the grid, fitted ones first."""
    dims = list(fits["phi5"].dims)
    all_idx = [dict(zip(dims, i)) for i in np.ndindex(*[fits.sizes[d] for d in dims])] if dims \
        else [{}]
    fitted = [i for i in all_idx if str(fits.isel(i).censored.values) == "none"] if dims else all_idx
    pool = fitted or all_idx
    if len(pool) <= max_combos:
        return pool
    pick = np.unique(np.linspace(0, len(pool) - 1, max_combos).round().astype(int))
    return [pool[k] for k in pick]


def derived_table(ds: xr.Dataset):
    """The ``derived_*`` variables as a flat table (one row per grid point), or None."""
    names = [v for v in ds.data_vars if v.startswith("derived_")]
    if not names:
        return None
    df = ds[names].to_dataframe().reset_index()
    drop = [c for c in df.columns if c in ("trial", "sample")]
    return df.drop(columns=drop).drop_duplicates()


def plain_text(text: str) -> str:
    """Docstring markup (``code``, :func:`name`, *emphasis*) as plain text for a reader."""
    import re
    text = re.sub(r":[a-z]+:`~?([^`]+)`", r"\1", text)
    text = re.sub(r"``([^`]+)``", r"\1", text)
    return re.sub(r"(?<![\w*])\*([^*\s][^*]*?)\*(?![\w*])", r"\1", text)


def fits_table(fits: xr.Dataset):
    """The per-combination fits as the report shows them: φ̄ values as labelled text."""
    df = fits_to_frame(fits)
    out = df[[c for c in df.columns if c in set(fits.coords)]].copy()
    probs = str(fits.attrs.get("probabilities", "0.05,0.95")).split(",")
    for nm in [prob_name(float(p)) for p in probs if p.strip()]:
        for suffix in ("", "_lo", "_hi"):
            v = nm + suffix
            if v + "_flag" in df.columns:
                raw = df[v + "_unclipped"] if v + "_unclipped" in df.columns else df[v]
                out[v] = [phi_text(a, f, r) for a, f, r in zip(df[v], df[v + "_flag"], raw)]
            elif v in df.columns:
                out[v] = df[v]
    for c in ("separation", "method", "censored", "separation_gap_lo", "separation_gap_hi",
              "beta1_nonpositive", "n_trials", "n_clogged", "n_failed", "n_pending"):
        if c in df.columns:
            out[c] = df[c]
    return out


def _fmt_table(df, max_rows=200):
    if df is None or len(df) == 0:
        return "<p>(none)</p>"
    return df.head(max_rows).to_html(index=False, float_format=lambda v: f"{v:.4g}", border=0,
                                     na_rep="–", escape=True)


def _save(fig, out_dir, name):
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    (out_dir / f"{name}.png").write_bytes(buf.getvalue())
    fig.savefig(out_dir / f"{name}.pdf")
    plt.close(fig)
    return base64.b64encode(buf.getvalue()).decode("ascii")


def _safe(s):
    return "".join(ch if ch.isalnum() or ch in "-_" else "_" for ch in s)


def write_report(ds: xr.Dataset, fits: xr.Dataset, out_dir: pathlib.Path, *, max_combos: int = 4,
                 axes: list[str] | None = None, regime_axes: tuple[str, str] | None = None,
                 survival: bool = True, fits_note: str = "") -> pathlib.Path:
    """Write ``out_dir/index.html`` and its figures; return the HTML path.

    ``axes``: axes for the φ̄5/φ̄95-against-axis figures (default: every axis with > 1 value);
    ``regime_axes``: the two axes of the regime map (default: the first two axes, if any);
    ``fits_note``: sentences on where the data and fits come from (shown under the banners).

    Raises :class:`analysis.state.NoFinishedTrial` (before writing anything) when no trial of
    ``ds`` is done. A dataset with pending trials gets a "N of M trials pending" banner; fits that
    do not record ``ds``'s fingerprint get a "fits from another dataset" banner.
    """
    counts = require_done(ds, "the dataset")
    current, stale_why = fits_current(fits, ds)
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    figs: list[tuple[str, str, str]] = []  # (name, base64 png, caption)

    def add(name, fig, caption):
        figs.append((name, _save(fig, out_dir, name), caption))

    combos = choose_combinations(fits, max_combos)
    for k, idx in enumerate(combos):
        lab = plots.combo_label(fits, idx)
        add(f"fig12_probability_{k}", plots.probability_figure(ds, fits, idx),
            f"Clog fraction N_j/N_t against φ̄ with the fitted log-odds model (4.1) — {lab} "
            "(cf. figure 12). Look at where the fitted curve crosses P = 0.05 and 0.95 against the "
            "measured fractions.")
        add(f"fig22_ci_band_{k}", plots.ci_band_figure(ds, fits, idx),
            f"Bootstrap 95 % CI of φ̄ at each P, bars at φ̄5/φ̄95 — {lab} (cf. figure 22). Look at "
            "the bar widths: a wide bar is where more trials would narrow the answer.")
    ax_names = plots.axes_of(fits) if axes is None else list(axes)
    for a in ax_names:
        add(f"fig13_phi_vs_{_safe(a)}", plots.phi_vs_axis_figure(fits, a),
            f"φ̄5 and φ̄95 against {a} with 95 % CI bars; light: clogging in 5–95 % of cases, dark: "
            "in at least 95 % (cf. figures 13, 15–21, 23). ▲: no clog up to the largest tested φ̄. "
            f"Look at how the band moves and widens with {a}.")
    if regime_axes is None and len(ax_names) >= 2:
        regime_axes = (ax_names[0], ax_names[1])
    if regime_axes is not None:
        add("regime_map", plots.regime_map_figure(fits, *regime_axes),
            f"Regime map of φ̄5 over {regime_axes[0]} × {regime_axes[1]}. Look at where φ̄5 is "
            "low: there a dilute suspension already clogs.")
    ts_idx = combos[0] if combos else {}
    add("fig8_9_timeseries", plots.timeseries_figure(ds, {k: v for k, v in ts_idx.items()}),
        "⟨v⟩ of moving particles against D̄ (cf. figure 8) and cumulative exits against time "
        "(cf. figure 9) of chosen trials. Look for the exit rate falling before a clog "
        "(arches propagating) and ⟨v⟩ dropping to zero at it.")
    add("fig2_dlvo", plots.dlvo_figure(ds), "Total DLVO force F_e against separation ζ for the "
        "campaign's Hamaker constants (table 1's when the campaign has none) (cf. figure 2). Look "
        "at the depth of the attractive minimum and the height of any barrier before it: they "
        "decide whether a particle touching a wall or another particle stays there.")

    tag = plots.provenance_tag(ds.attrs)
    parts = ["<!DOCTYPE html><html><head><meta charset='utf-8'>",
             f"<title>{html.escape(str(ds.attrs.get('campaign_name', 'campaign')))} — clogging report"
             f"{' [' + html.escape(tag) + ']' if tag else ''}</title>",
             f"<style>{_CSS}</style></head><body>"]
    if str(ds.attrs.get("synthetic", "no")).lower() == "yes":
        parts.append("<div class='banner'>SYNTHETIC DATA — outcomes drawn from the "
                     "synthetic-logistic statistical model, not from a simulation.</div>")
    if str(ds.attrs.get("fidelity", "unknown")) not in ("paper", "synthetic"):
        parts.append(f"<div class='fid'>Fidelity: {html.escape(str(ds.attrs.get('fidelity')))} "
                     "(not the paper's tier: d/δx 10, BGK τ 1, f64)</div>")
    if str(ds.attrs.get("reduced_scene", "no")).lower() != "no":
        parts.append("<div class='fid'>Reduced scene (not the paper's test cell / stop distance): "
                     f"{html.escape(str(ds.attrs.get('reduced_scene_differs', '')))}</div>")
    pending = pending_text(counts)
    if pending:
        parts.append(f"<div class='banner pending'>INCOMPLETE CAMPAIGN — {html.escape(pending)} "
                     f"({counts['done']} done, {counts['failed']} failed): every number below is "
                     "from the finished trials only.</div>")
    if int(ds.attrs.get("corrupt_records", 0) or 0):
        parts.append("<div class='banner corrupt'>DAMAGED RECORDS — "
                     f"{html.escape(str(ds.attrs.get('corrupt_records_note', '')))}.</div>")
    if not current:
        parts.append(f"<div class='banner stale'>FITS FROM ANOTHER DATASET — {html.escape(stale_why)}"
                     "; the fits table and the figures may not match the trials shown.</div>")
    if fits_note:
        parts.append(f"<p class='note'>{html.escape(fits_note)}</p>")
    parts.append(f"<h1>Clogging report: {html.escape(str(ds.attrs.get('campaign_name', '')))}</h1>")
    synthetic = str(ds.attrs.get("synthetic", "no")).lower() == "yes"
    keys = ("title", "model", "synthetic", "fidelity", "numerics_resolution",
            "numerics_collision", "numerics_tau", "numerics_precision", "fidelity_budget",
            "reduced_scene", "reduced_scene_differs", "campaign_hash", "code_version", "created",
            "stop_D", "trials", "zip_dims")
    if synthetic:  # a statistical model has no lattice, scene or error budget
        keys = tuple(k for k in keys if not k.startswith(("numerics_", "fidelity_budget",
                                                          "reduced_scene")))
    meta = {k: ds.attrs.get(k, "") for k in keys}
    meta.update({k: fits.attrs.get(k, "") for k in ("analysis", "analysis_method", "ci_method",
                                                     "n_boot", "analysis_seed", "ci_level",
                                                     "dataset_hash")})
    meta["trial counts"] = (f"{counts['total']} ({counts['done']} done, {counts['failed']} failed, "
                      f"{counts['pending']} pending)")
    parts.append("<table>" + "".join(f"<tr><th>{html.escape(k)}</th><td style='text-align:left'>"
                                     + (budget_html(v) if k == "fidelity_budget" else html.escape(str(v)))
                                     + "</td></tr>" for k, v in meta.items())
                 + "</table>")
    parts.append("<h2>Fits per combination</h2>")
    parts.append(_fmt_table(fits_table(fits)))
    parts.append("<p>φ̄ values are labelled where they are not estimates inside the tested range: "
                 "<i>extrapolated</i> (outside the tested φ̄, inside the physical 0–0.36), "
                 "<i>censored</i> (the fit gives a value beyond 0–0.36: shown as ≤ 0 or ≥ 0.36), "
                 "<i>unbounded</i> (±∞: the bootstrap gives no bound on that side).</p>")
    parts.append("<details><summary>How separation and censoring are labelled</summary><pre>"
                 f"{html.escape(plain_text(str(fits.attrs.get('flags_doc', ''))))}</pre></details>")
    multi_html = ""
    try:
        from .multifit import fit_multi

        mf = fit_multi(ds)
        if len(mf.names) + len(mf.dropped) > 2:
            gone = (f" Dropped, not identifiable from the finished trials: "
                    f"{html.escape(mf.describe_dropped())}." if mf.dropped else "")
            multi_html = ("<h2>Multi-parameter log-odds fit (4.1)</h2><p>ln(P/(1−P)) = β0 + Σ β_i X_i "
                          f"over {', '.join(mf.names[1:]) or 'no covariate'}; {mf.n_trials} "
                          f"finished trials; separation: {'yes' if mf.separated else 'no'}; "
                          f"method: {mf.method}.{gone}</p>" + _fmt_table(mf.table))
    except Exception as exc:
        multi_html = (f"<h2>Multi-parameter log-odds fit (4.1)</h2><p>not fitted: "
                      f"{html.escape(type(exc).__name__)}: {html.escape(str(exc))}</p>")
    parts.append(multi_html)
    if survival:
        parts.append("<h2>Time-to-clog survival model (exponential, right-censored)</h2>")
        try:
            from .survival import fit_survival

            sv = fit_survival(ds)
            shown = combos[:2]
            for k, idx in enumerate(shown):
                add(f"survival_{k}", plots.survival_figure(ds, sv, idx),
                    "P(clog) for other run lengths from the exponential time-to-clog model "
                    f"(right-censored at the stop) — {plots.combo_label(fits, idx)}. Look at how "
                    "much P(clog) would change with a longer or shorter run than D̄ stop.")
            if len(combos) > len(shown):
                parts.append(f"<p>Survival figures are drawn for the first {len(shown)} of the "
                             f"{len(combos)} combinations shown above, to keep the report short; "
                             "the table below has the model of every combination.</p>")
            sdf = sv[["gamma0", "gamma1", "loglin_status", "gof_stat", "gof_df", "gof_p",
                      "exponential_ok"]].to_dataframe().reset_index()
            parts.append("<p>Constant-hazard check: likelihood-ratio test of the clog rate in the "
                         "first vs the second half of the run, per combination (small p: the "
                         "exponential form is not supported and P at other run lengths should not "
                         "be extrapolated).</p>")
            parts.append(_fmt_table(sdf))
        except Exception as exc:
            parts.append(f"<p>survival fit failed: {html.escape(type(exc).__name__)}: "
                         f"{html.escape(str(exc))}</p>")
    parts.append("<h2>Figures</h2>")
    for name, b64, cap in figs:
        parts.append(f"<figure id='{name}'><img alt='{html.escape(name)}' "
                     f"src='data:image/png;base64,{b64}'><figcaption>{html.escape(cap)} "
                     f"Files: {name}.png, {name}.pdf</figcaption></figure>")
    parts.append("<h2>Derived parameters</h2>")
    parts.append(_fmt_table(derived_table(ds)))
    if ds.attrs.get("campaign_yaml"):
        parts.append("<h2>Campaign file</h2><pre>" + html.escape(str(ds.attrs["campaign_yaml"]))
                     + "</pre>")
    parts.append("</body></html>")
    path = out_dir / "index.html"
    path.write_text("\n".join(parts), encoding="utf-8")
    return path
