"""The speed-vs-error page's section on the calibrated hydrodynamic radius: each candidate
configuration's particle-case errors with ΔR (records of
:func:`solver.verification.accuracy.run_calibrated`) beside its nominal errors and cost from the
grid, and whether it meets issue 12's bar for a ``fast`` tier: |error| no larger than the paper
tier's on every case, at no more than 1/3 of the paper tier's projected trial cost (both from the
same grid). Every sentence is generated from the numbers."""
from __future__ import annotations

from analysis.accuracy_plots import by_config, config_key, config_label
from analysis.poiseuille_note import bar_reason

#: the cost bar of a ``fast`` tier, as a fraction of the paper tier's projected trial time
FAST_COST_MAX = 1.0 / 3.0
#: errors within this fraction of the paper tier's count as equal (round-off, as the page's
#: dominance rule)
TIE = 0.01


def assess(calibrated: list[dict], grid: list[dict], paper: dict) -> list[dict]:
    """Per calibrated configuration: {"config", "radius_offset_lu", "errors" {case: (nominal,
    calibrated)}, "cost_ratio", "worse" [cases whose |error| exceeds the paper tier's], "cheap"
    (cost ratio ≤ :data:`FAST_COST_MAX`), "qualifies"}. ``paper``: the paper tier's budget
    (:func:`solver.verification.accuracy.tier_budgets`); cases without a calibrated record (no
    particle: Poiseuille) keep the nominal error."""
    nominal = by_config(grid)
    p_cost = paper.get("projected_trial_hours")
    out = []
    for cfg in sorted({config_key(r) for r in calibrated}):
        nom = nominal.get(cfg, {"errors": {}, "cost_h": None})
        cal = {r["case"]: r for r in calibrated if config_key(r) == cfg}
        errors, worse = {}, []
        for case, budget in sorted(paper["errors"].items()):
            n = nom["errors"].get(case)
            c = cal[case].get("error") if case in cal else n
            errors[case] = (n, c)
            if c is None or abs(c) > budget * (1 + TIE):
                worse.append(case)
        ratio = nom["cost_h"] / p_cost if nom["cost_h"] is not None and p_cost else None
        cheap = ratio is not None and ratio <= FAST_COST_MAX
        out.append({"config": cfg, "radius_offset_lu": next(iter(cal.values()))["radius_offset_lu"],
                    "errors": errors, "cost_ratio": ratio, "worse": worse, "cheap": cheap,
                    "qualifies": cheap and not worse})
    return out


def _exact(grid, cfg, case, budget) -> str:
    """The Poiseuille case's exact reading (:func:`analysis.poiseuille_note.bar_reason`)."""
    if case != "poiseuille":
        return ""
    rec = next((g for g in grid if g["case"] == case and config_key(g) == cfg), None)
    return bar_reason(rec, budget) if rec else ""


def _f(x, nd=3):
    return "–" if x is None else f"{x:+.{nd}g}"


def section(calibrated: list[dict], grid: list[dict], paper: dict, command: str) -> list[str]:
    """Markdown lines of the section (empty without records)."""
    if not calibrated:
        return []
    rows = assess(calibrated, grid, paper)
    cases = sorted(paper["errors"])
    L = ["", "## Calibrated hydrodynamic radius: candidates for a `fast` tier", "",
         f"*Rows of `{command}`.* Each configuration's particle cases rerun with the particles "
         "mapped at R + ΔR (ΔR from `clogcampaign/data/hydrodynamic_radius.json`; contacts and "
         "DLVO keep R); Poiseuille has no particle and keeps its nominal error. Cost: the nominal "
         "row's projected trial (the calibrated mapping's own cost is not measured), against the "
         f"paper tier's. Bar for a `fast` tier (issue 12): |error| ≤ the paper tier's on every "
         f"case (within {TIE:.0%}) at ≤ {FAST_COST_MAX:.2g} of its cost.", "",
         "| configuration | ΔR (δx) | " + " | ".join(f"{c}: nominal → calibrated" for c in cases)
         + " | cost ÷ paper | cases worse than the paper tier | meets the bar |",
         "|" + "---|" * (len(cases) + 5)]
    for r in rows:
        cells = [f"{_f(n)} → {_f(c)}" if n != c else f"{_f(n)} (no particle)"
                 for n, c in (r["errors"][k] for k in cases)]
        cost = "–" if r["cost_ratio"] is None else f"{r['cost_ratio']:.2f}"
        L.append(f"| {config_label(r['config'])} | {r['radius_offset_lu']:+.4f} | "
                 + " | ".join(cells) + f" | {cost} | {', '.join(r['worse']) or 'none'} | "
                 + ("yes" if r["qualifies"] else "no") + " |")
    L += [""]
    paper_row = ", ".join(f"{c} {paper['errors'][c]:.3g}" for c in cases)
    L.append(f"- Paper tier's |error| budget: {paper_row}.")
    ok = [r for r in rows if r["qualifies"]]
    if ok:
        L.append("- Meet the bar: " + "; ".join(
            f"{config_label(r['config'])} ({r['cost_ratio']:.2f}× the paper tier's cost)" for r in ok)
                 + ".")
    else:
        L.append("- No candidate meets the bar.")
    tol = {g["case"]: g["tolerance"] for g in grid if g.get("tolerance") is not None}
    for r in rows:
        if r["qualifies"]:
            continue
        why = []
        if not r["cheap"]:
            why.append("its cost is "
                       + ("not measured" if r["cost_ratio"] is None else f"{r['cost_ratio']:.2f}×"))
        for case in r["worse"]:
            n, c = r["errors"][case]
            failed = next((x.get("failed") or x.get("refused") for x in calibrated
                           if x["case"] == case and config_key(x) == r["config"]), None)
            why.append(f"{case} {_f(c)}" + (f" ({failed})" if c is None and failed else "")
                       + f" against {paper['errors'][case]:.3g}"
                       + (f" (verification tolerance {tol[case]:g})" if case in tol else "")
                       + (" (no particle: ΔR cannot move it" + _exact(grid, r["config"], case,
                                                                       paper["errors"][case]) + ")"
                          if n == c else ""))
        L.append(f"- {config_label(r['config'])}: " + "; ".join(why) + ".")
    L += approach_lines(calibrated, grid)
    return L


def _approach(rec) -> str:
    det = (rec or {}).get("details") or {}
    if rec is None or rec.get("error") is None or "St_B" not in det:
        return "–" if rec is None else f"not measured ({rec.get('failed') or rec.get('refused')})"
    return f"{det['St_B']:.3g} / {det['St_B_last_step_before_contact']:.3g}"


def approach_lines(calibrated: list[dict], grid: list[dict]) -> list[str]:
    """One bullet on the no-rebound case: the collision each record measured, as St_B at the
    push's switch-off (the case's target 0.4 ± 10 %) and at the last step before contact, nominal
    → calibrated per configuration (from the records' details)."""
    cal = {config_key(r): r for r in calibrated if r["case"] == "no_rebound"}
    if not cal:
        return []
    nom = {config_key(g): g for g in grid if g["case"] == "no_rebound"}
    parts = [f"{config_label(k)} {_approach(nom.get(k))} → {_approach(cal[k])}" for k in sorted(cal)]
    return ["- no_rebound, the collision each record measured: St_B at the push's switch-off / at "
            "the last step before contact, nominal → calibrated: " + "; ".join(parts) + "."]
