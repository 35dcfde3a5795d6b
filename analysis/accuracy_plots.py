"""Speed against error (issue 7): the Pareto plot, the table and the generated page
``docs/speed-vs-error.md`` from the records of :func:`solver.verification.accuracy.run_accuracy`
(plain dicts; nothing here imports the solver). Every number on the page comes from the records.

Rules the page states and applies (:func:`classify_tier`):

* a configuration *dominates* a tier when its projected reference-trial time is no larger, its
  |error| is no larger (within 1 %, round-off) on every case, and it is either ≥ 10 % cheaper or
  ≥ 10 % more accurate on some case; only configurations with every case measured count;
* a tier is **fit for final maps** when on every case its |error| is within the verification
  tolerance or no larger than the paper tier's own |error| (the paper's fidelity is the accepted
  reference); **fit for production with a stated bias** when every |error| is within the
  tolerance or within 2× the paper tier's; otherwise **screening only** (locating the transition,
  choosing φ̄ ranges, pilot runs), whose maps must be confirmed at a finer tier.
"""
from __future__ import annotations

import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

CASE_TITLES = {
    "sphere_drag": "sphere-array drag vs Zick & Homsy (c = 0.125)",
    "poiseuille": "channel flow vs Poiseuille (w = 1.8 d)",
    "lubrication": "two-sphere approach vs Stokes + (2.11), worst ζ",
    "equilibrium": "DLVO–hydrodynamic equilibrium (figure 4 in fluid)",
    "no_rebound": "no rebound at St_B = 0.4 (figure 3a)",
}
#: which scenes a case matters for (used in the recommendation)
ELECTROSTATIC_ONLY = ("equilibrium",)
FIT_FACTOR = 2.0
#: dominance thresholds: |errors| within ERR_EQUAL (relative) count as equal (round-off, e.g. f32
#: against f64); "better" means cheaper by COST_MARGIN (beyond the timing noise of a loaded
#: machine) or more accurate by BETTER on some case
ERR_EQUAL = 0.01
COST_MARGIN = 0.10
BETTER = 0.10


def config_key(r) -> tuple:
    return (int(r["resolution"]), r["collision"], float(r["tau"]), r["precision"])


def config_label(key) -> str:
    res, col, tau, pre = key
    return f"d/δx {res}, {col.upper()} τ {tau:g}, {pre}"


def cases_of(records) -> list[str]:
    seen = []
    for r in records:
        if r["case"] not in seen:
            seen.append(r["case"])
    return seen


def pareto_front(points) -> list[int]:
    """Indices of the non-dominated (cost, |error|) pairs, both minimised, sorted by cost
    (a point is dominated when another is no worse in both and better in one). Points with a
    None or non-finite entry are skipped."""
    idx = [i for i, p in enumerate(points) if p[0] is not None and p[1] is not None
           and math.isfinite(p[0]) and math.isfinite(p[1])]
    front = []
    for i in idx:
        ci, ei = points[i]
        if not any(points[j][0] <= ci and points[j][1] <= ei and (points[j][0] < ci or points[j][1] < ei)
                   for j in idx if j != i):
            front.append(i)
    return sorted(front, key=lambda i: points[i][0])


def by_config(records) -> dict:
    """{config key: {"cost_h": projected hours or None, "errors": {case: error or None},
    "refused": {case: reason}, "seconds_per_step": ...}}"""
    out = {}
    for r in records:
        k = config_key(r)
        c = out.setdefault(k, {"cost_h": None, "seconds_per_step": None, "errors": {},
                               "refused": {}, "failed": {}, "cost_refused": None})
        if r.get("projected_trial_seconds") is not None:
            c["cost_h"] = r["projected_trial_seconds"] / 3600.0
            c["seconds_per_step"] = r["seconds_per_step"]
        if r.get("cost_refused"):
            c["cost_refused"] = r["cost_refused"]
        c["errors"][r["case"]] = r.get("error")
        if r.get("refused"):
            c["refused"][r["case"]] = r["refused"]
        if r.get("failed"):
            c["failed"][r["case"]] = r["failed"]
    return out


def dominating(records, tier_key, cases=None) -> list[tuple]:
    """Configurations that dominate ``tier_key`` (rule in the module docstring), with every case
    in ``cases`` measured for both; sorted by projected time."""
    cfg = by_config(records)
    cases = cases or cases_of(records)
    t = cfg.get(tier_key)
    if t is None or t["cost_h"] is None:
        return []
    te = t["errors"]
    if any(te.get(c) is None for c in cases):
        return []
    out = []
    for k, c in cfg.items():
        if k == tier_key or c["cost_h"] is None or any(c["errors"].get(x) is None for x in cases):
            continue
        no_worse = all(abs(c["errors"][x]) <= abs(te[x]) * (1 + ERR_EQUAL) for x in cases)
        better = (c["cost_h"] <= (1 - COST_MARGIN) * t["cost_h"]
                  or any(abs(c["errors"][x]) <= (1 - BETTER) * abs(te[x]) for x in cases))
        if c["cost_h"] <= t["cost_h"] and no_worse and better:
            out.append(k)
    return sorted(out, key=lambda k: cfg[k]["cost_h"])


def classify_tier(budget: dict, paper: dict, tolerances: dict) -> tuple[str, list[str]]:
    """(class, reasons) of a tier budget against the paper tier's (rules in the module docstring)."""
    worst = "fit for final maps"
    reasons = []
    for case, e in budget["errors"].items():
        tol = tolerances.get(case)
        ep = paper["errors"].get(case)
        if tol is not None and e <= tol:
            continue
        if ep is not None and e <= ep * (1 + 1e-9):
            continue
        if ep is not None and e <= FIT_FACTOR * ep:
            reasons.append(f"{case}: |error| {e:.3g} ≤ {FIT_FACTOR:g}× paper tier's {ep:.3g}")
            if worst == "fit for final maps":
                worst = "fit for production with a stated bias"
            continue
        reasons.append(f"{case}: |error| {e:.3g} > tolerance {tol:g} and > {FIT_FACTOR:g}× paper "
                       f"tier's {ep:.3g}" if ep is not None else f"{case}: |error| {e:.3g}")
        worst = "screening only"
    return worst, reasons


# ---------------------------------------------------------------------------------------------
# plot
# ---------------------------------------------------------------------------------------------
_COLORS = {("bgk", 1.0): "k", ("trt", 0.8): "tab:blue", ("trt", 1.5): "tab:orange",
           ("trt", 2.0): "tab:red"}
_MARKERS = {"f64": "o", "f32": "^"}


def plot_pareto(records, budgets, path) -> str:
    """|error| per case against projected reference-trial time (h), one panel per case; the
    Pareto front of each panel drawn as a step line, the tier configurations ringed and named,
    the verification tolerance dashed. Refused or missing points are left out. Returns ``path``."""
    cases = cases_of(records)
    n = len(cases)
    ncol = min(3, n)
    nrow = int(math.ceil(n / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.6 * ncol, 3.8 * nrow), squeeze=False)
    tiers = {(b["resolution"], b["collision"], float(b["tau"]), b["precision"]): name
             for name, b in budgets.items()}
    for ax, case in zip(axes.flat, cases):
        rows = [r for r in records if r["case"] == case and r.get("error") is not None
                and r.get("projected_trial_seconds") is not None]
        pts = [(r["projected_trial_seconds"] / 3600.0, max(abs(r["error"]), 1e-7)) for r in rows]
        for r, (x, y) in zip(rows, pts):
            ax.scatter(x, y, s=12 + 3 * r["resolution"], marker=_MARKERS.get(r["precision"], "o"),
                       color=_COLORS.get((r["collision"], float(r["tau"])), "0.5"),
                       alpha=0.8, lw=0)
            name = tiers.get(config_key(r))
            if name:
                ax.scatter(x, y, s=150, facecolor="none", edgecolor="g", lw=1.6)
                ax.annotate(name, (x, y), textcoords="offset points", xytext=(6, 6), fontsize=8,
                            color="g")
        front = pareto_front(pts)
        if front:
            fx = [pts[i][0] for i in front]
            fy = [pts[i][1] for i in front]
            ax.step(fx, fy, where="post", color="0.4", lw=0.9, ls="-", label="Pareto front")
        tol = rows[0]["tolerance"] if rows else None
        if tol:
            ax.axhline(tol, color="0.5", ls="--", lw=0.8, label=f"tolerance {tol:g}")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("projected reference trial (h)")
        ax.set_ylabel(f"|error| ({rows[0]['error_units'] if rows else ''})")
        ax.set_title(CASE_TITLES.get(case, case), fontsize=8.5)
        ax.legend(fontsize=7, loc="lower left")
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    # legend of colours/markers in the last free panel or the first
    lax = list(axes.flat)[n] if n < nrow * ncol else axes.flat[0]
    for (col, tau), c in _COLORS.items():
        lax.scatter([], [], color=c, label=f"{col.upper()} τ {tau:g}")
    for p, m in _MARKERS.items():
        lax.scatter([], [], color="0.5", marker=m, label=p)
    lax.scatter([], [], facecolor="none", edgecolor="g", s=150, label="fidelity tier")
    lax.legend(fontsize=8, loc="center" if n < nrow * ncol else "upper right")
    fig.suptitle("speed against error (marker size ∝ d/δx)", fontsize=10)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return str(path)


# ---------------------------------------------------------------------------------------------
# table and page
# ---------------------------------------------------------------------------------------------
def _fmt(x, spec="{:+.3g}"):
    return "—" if x is None else spec.format(x)


def table_rows(records) -> tuple[list[str], list[list[str]]]:
    """Header and rows: one row per configuration, the signed error per case (or 'refused'),
    seconds per step and projected trial hours."""
    cases = cases_of(records)
    cfg = by_config(records)
    head = ["d/δx", "collision", "τ", "prec."] + cases + ["s/step", "trial (h)"]
    rows = []
    for k in sorted(cfg, key=lambda k: (k[3], k[1], k[2], k[0])):
        c = cfg[k]
        errs = ["refused" if x in c["refused"] and c["errors"].get(x) is None
                else "failed" if x in c["failed"] else _fmt(c["errors"].get(x)) for x in cases]
        cost = ["refused", "refused"] if c["cost_refused"] else \
            [_fmt(c["seconds_per_step"], "{:.3g}"), _fmt(c["cost_h"], "{:.3g}")]
        rows.append([str(k[0]), k[1].upper(), f"{k[2]:g}", k[3]] + errs + cost)
    return head, rows


def text_table(records) -> str:
    head, rows = table_rows(records)
    w = [max(len(h), *(len(r[i]) for r in rows)) if rows else len(h) for i, h in enumerate(head)]
    lines = ["  ".join(h.rjust(w[i]) for i, h in enumerate(head))]
    lines += ["  ".join(c.rjust(w[i]) for i, c in enumerate(r)) for r in rows]
    return "\n".join(lines)


def _md_table(head, rows) -> str:
    out = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out)


def page(records, budgets, png_name: str, meta: dict, variants=None, calibrated=None) -> str:
    """The markdown of ``docs/speed-vs-error.md`` (every number from ``records``/``budgets``/``meta``;
    ``variants``: {"drag": records, "trial": records} of the PSM variant sweep,
    :mod:`analysis.psm_variants_page`; ``calibrated``: records of
    :func:`solver.verification.accuracy.run_calibrated`, :mod:`analysis.calibrated_page`)."""
    cases = cases_of(records)
    tol = {r["case"]: r["tolerance"] for r in records}
    units = {r["case"]: r["error_units"] for r in records}
    L = ["# Speed against error", "",
         f"*Generated by `{meta.get('command', 'clog bench accuracy')}` on {meta.get('date', '?')}"
         f" (commit {meta.get('commit', '?')}); do not edit by hand.*", "",
         "Each verification case that matters for clogging, run at every configuration of the "
         "grid, against the measured cost of that configuration: seconds per coupled LBM step on "
         "the paper's test cell (w/d 1.8, h/d 15, l/d 20, 5 ridges, St 0.1) filled at φ̄ = 0.2, and "
         "the projected wall time of the paper's reference trial (D̄ = 200): steps = D̄ d/(⟨v⟩ δt), "
         "δt = ν* δx²/ν, ν* = (τ − ½)/3, times seconds per step. The projection uses the nominal "
         "⟨v⟩; a filling channel moves slower, which lengthens every configuration's trial alike.",
         "", "## Machine", ""]
    for k in ("machine", "cpu_count", "numba_threads_errors", "numba_threads_cost", "loadavg_cost",
              "errors_source", "cost_steps", "note"):
        if k in meta:
            L.append(f"- {k.replace('_', ' ')}: {meta[k]}")
    L += ["", "## Error definitions", "",
          "| case | error | units | verification tolerance |", "|---|---|---|---|"]
    defs = meta.get("definitions", {})
    for c in cases:
        L.append(f"| {c} | {defs.get(c, CASE_TITLES.get(c, c))} | {units[c]} | {tol[c]:g} |")
    # tiers
    L += ["", "## Fidelity tiers: measured error budget and cost", "",
          "Error budget = max |error| per case at the tier's configuration (units as above)."]
    head = ["tier", "configuration"] + cases + ["s/step", "trial (h)", "speed-up vs paper"]
    rows = []
    pb = budgets.get("paper")
    for name, b in budgets.items():
        key = (b["resolution"], b["collision"], float(b["tau"]), b["precision"])
        sp = (pb["projected_trial_hours"] / b["projected_trial_hours"]
              if pb and pb.get("projected_trial_hours") and b.get("projected_trial_hours") else None)
        rows.append([name, config_label(key)] + [_fmt(b["errors"].get(c), "{:.3g}") for c in cases]
                    + [_fmt(b["seconds_per_step"], "{:.3g}"), _fmt(b["projected_trial_hours"], "{:.3g}"),
                       _fmt(sp, "{:.2f}×")])
    L += ["", _md_table(head, rows), ""]
    # dominance
    L += ["## Does another configuration dominate a tier?", "",
          f"Rule: a configuration dominates a tier when its projected trial time is no larger, its "
          f"|error| is no larger on every case (differences within {ERR_EQUAL:.0%} of the tier's, "
          f"e.g. f32 against f64 round-off, count as equal), and it is at least {COST_MARGIN:.0%} "
          f"cheaper or at least {BETTER:.0%} more accurate on some case; only configurations with "
          f"every case measured count. Costs on a loaded machine are noisy by ≈ 10–20 %: a "
          f"dominating configuration above 0.8× the tier's cost is marked 'cost within noise'.", ""]
    cfg = by_config(records)
    any_dom = False
    for name, b in budgets.items():
        key = (b["resolution"], b["collision"], float(b["tau"]), b["precision"])
        doms = dominating(records, key, cases)
        if not doms:
            L.append(f"- **{name}** ({config_label(key)}): not dominated.")
            continue
        any_dom = True
        items = []
        for k in doms:
            r = cfg[k]["cost_h"] / cfg[key]["cost_h"]
            items.append(f"{config_label(k)} ({r:.2f}× the cost"
                         + (", cost within noise" if r > 0.8 else "") + ")")
        L.append(f"- **{name}** ({config_label(key)}) is dominated by: " + "; ".join(items) + ".")
    if any_dom:
        L += ["", "The tier definitions are the lead's decision; the lines above are measurements."]
    # recommendation
    L += ["", "## Recommendation (generated from the numbers)", "",
          f"Rules: a tier is *fit for final maps* when on every case its |error| is within the "
          f"verification tolerance or no larger than the paper tier's own; *fit for production with "
          f"a stated bias* when within the tolerance or {FIT_FACTOR:g}× the paper tier's; otherwise "
          f"*screening only* (locating the transition, choosing φ̄ ranges, pilot runs; confirm at a "
          f"finer tier). Mechanical scenes (Ad_w = Ad_p = 0) skip the electrostatic-only cases "
          f"({', '.join(ELECTROSTATIC_ONLY)}).", ""]
    if pb:
        for name, b in budgets.items():
            if not b["errors"]:
                L.append(f"- **{name}**: no measured errors.")
                continue
            cls, why = classify_tier(b, pb, tol)
            mech = {k: v for k, v in b["errors"].items() if k not in ELECTROSTATIC_ONLY}
            cls_m, _ = classify_tier({"errors": mech}, pb, tol)
            sp = (pb["projected_trial_hours"] / b["projected_trial_hours"]
                  if pb.get("projected_trial_hours") and b.get("projected_trial_hours") else None)
            L.append(f"- **{name}**: {cls} (electrostatic scenes); {cls_m} (mechanical scenes)"
                     + (f"; {sp:.2f}× faster than the paper tier" if sp and name != "paper" else "")
                     + (". " + "; ".join(why) if why else "") + ".")
        L += ["", "Whether the cheaper tiers change the clogging probability P beyond its sampling "
              "error is the separate clogging-level check (docs/tier-check.md), not this page."]
    L += ["", "Configurations within the verification tolerance, per case:", ""]
    for c in cases:
        measured = [k for k, v in cfg.items() if v["errors"].get(c) is not None]
        ok = [k for k in measured if abs(cfg[k]["errors"][c]) <= tol[c]]
        costed = [k for k in ok if cfg[k]["cost_h"] is not None]
        cheapest = min(costed, key=lambda k: cfg[k]["cost_h"]) if costed else None
        L.append(f"- {c}: {len(ok)} of {len(measured)}"
                 + (f" (cheapest: {config_label(cheapest)}, {cfg[cheapest]['cost_h']:.3g} h)"
                    if cheapest else ""))
    L += ["", "## Observations (generated)", ""]
    L += observations(records)
    from analysis.poiseuille_note import agreement_lines
    L += agreement_lines(records)
    refused = sorted({(config_label(config_key(r)), r["case"], r["refused"]) for r in records
                      if r.get("refused")})
    if refused:
        L += ["", "## Refused", ""]
        L += [f"- {lab}, {case}: {why}" for lab, case, why in refused]
    failed = sorted({(config_label(config_key(r)), r["case"], r["failed"]) for r in records
                     if r.get("failed")})
    if failed:
        L += ["", "## Failed (ran and broke)", ""]
        L += [f"- {lab}, {case}: {why}" for lab, case, why in failed]
    if variants:
        from analysis.psm_variants_page import section
        L += section(variants.get("drag", []), meta.get("command", "clog bench accuracy"),
                     variants.get("trial"))
    if calibrated and "paper" in budgets:
        from analysis.calibrated_page import section as calibrated_section
        L += calibrated_section(calibrated, records, budgets["paper"],
                                meta.get("command", "clog bench accuracy"))
    L += ["", "## Plot", "", f"![speed against error]({png_name})", "",
          "Grey step line: the Pareto front of each case (no configuration is both cheaper and "
          "more accurate than a point on it). Green rings: the fidelity tiers.", "",
          "## All configurations", "", "Signed error per case (units above), seconds per coupled "
          "step, projected reference-trial hours.", "", _md_table(*table_rows(records)), ""]
    return "\n".join(L)


def observations(records) -> list[str]:
    """Generated statements: the |error| range per case (a case whose |error| changes by < 5 %
    over the whole grid does not discriminate between configurations), the f32-vs-f64 error
    difference and cost ratio, and the (collision, τ) with the smallest |error| at each
    resolution."""
    cfg = by_config(records)
    out = []
    for case in cases_of(records):
        ks = [k for k, v in cfg.items() if v["errors"].get(case) is not None]
        if not ks:
            continue
        e = {k: abs(cfg[k]["errors"][case]) for k in ks}
        lo, hi = min(e, key=e.get), max(e, key=e.get)
        flat = e[hi] <= 1.05 * e[lo] if e[lo] > 0 else e[hi] == 0
        out.append(f"- {case}: |error| from {e[lo]:.3g} ({config_label(lo)}) to {e[hi]:.3g} "
                   f"({config_label(hi)})" + (" — changes by < 5 % over the grid: this case does "
                                              "not discriminate between configurations" if flat else ""))
        best = {}
        for res in sorted({k[0] for k in ks}):
            at = [k for k in ks if k[0] == res]
            m = min(e[k] for k in at)
            best[res] = {f"{k[1].upper()} τ {k[2]:g}" for k in at if e[k] <= m * (1 + ERR_EQUAL)}
        common = set.intersection(*best.values())
        if common:
            out.append(f"  smallest |error| (ties within {ERR_EQUAL:.0%}) at every resolution: "
                       + ", ".join(sorted(common)))
        else:
            out.append("  smallest |error| per resolution: " + "; ".join(
                f"{r}: {', '.join(sorted(b))}" for r, b in best.items()))
        diffs = [abs(cfg[k]["errors"][case] - cfg[(k[0], k[1], k[2], "f64")]["errors"][case])
                 for k in ks if k[3] == "f32" and (k[0], k[1], k[2], "f64") in cfg
                 and cfg[(k[0], k[1], k[2], "f64")]["errors"].get(case) is not None]
        if diffs:
            out.append(f"  f32 − f64 error difference: at most {max(diffs):.2g} (case units)")
    ratios = sorted(cfg[k]["seconds_per_step"] / cfg[(k[0], k[1], k[2], "f64")]["seconds_per_step"]
                    for k in cfg if k[3] == "f32" and cfg[k]["seconds_per_step"]
                    and cfg.get((k[0], k[1], k[2], "f64"), {}).get("seconds_per_step"))
    if ratios:
        out.append(f"- cost f32/f64 per coupled step (same resolution and collision): median "
                   f"{ratios[len(ratios) // 2]:.2f}, range {ratios[0]:.2f}–{ratios[-1]:.2f}")
    return out


def write_page(records, budgets, doc_path, meta, png_path=None, variants=None,
               calibrated=None) -> tuple[str, str]:
    """Write the page and its PNG (next to it unless ``png_path``); returns both paths."""
    doc_path = str(doc_path)
    png_path = str(png_path) if png_path else os.path.splitext(doc_path)[0] + ".png"
    plot_pareto(records, budgets, png_path)
    rel = os.path.relpath(png_path, os.path.dirname(os.path.abspath(doc_path)))
    with open(doc_path, "w") as f:
        f.write(page(records, budgets, rel, meta, variants, calibrated))
    return doc_path, png_path
