"""``clog plan``: grid points, trials, derived parameters and (when known) cost of a campaign."""
from __future__ import annotations

from .errors import CampaignError
from .expand import points
from .models import get_model
from .spec import CampaignSpec, dims, grid_values, scene_differences


def plan_points(spec: CampaignSpec):
    """The points a campaign may run: its grid points, or for an adaptive campaign each
    combination of the other axes at every allowed φ̄ (``sampling.phi``)."""
    from .spec import allowed_phis, is_adaptive
    from .expand import Point
    if not is_adaptive(spec):
        return points(spec)
    return [Point(params=dict(c.params, phi=ph), index=c.index + (i,))
            for c in points(spec) for i, ph in enumerate(allowed_phis(spec))]


def derive_all(spec: CampaignSpec) -> list[dict]:
    model = get_model(spec.model)
    return [model.derive(spec, p.params) for p in plan_points(spec)]


def plan_table(spec: CampaignSpec) -> tuple[dict, list[dict]]:
    from .spec import allowed_phis, is_adaptive
    adaptive = is_adaptive(spec)
    pts = plan_points(spec)
    model = get_model(spec.model)
    rows = []
    total_cost = 0.0
    have_cost = True
    worst: dict = {}     # adaptive: the dearest allowed φ̄ of each combination bounds its cost
    for p in pts:
        row = dict(p.params)
        derived = model.derive(spec, p.params)
        row.update({k: v for k, v in derived.items() if k not in row})
        cost = getattr(model, "cost_seconds", None)
        c = cost(spec, p.params, derived) if cost is not None else None
        if c is not None:
            row["est_trial_s"] = c
            if adaptive:
                worst[p.index[:-1]] = max(worst.get(p.index[:-1], 0.0), c)
            else:
                total_cost += c * spec.trials
        else:
            have_cost = False
        rows.append(row)
    if adaptive:
        sm = spec.sampling
        total_cost = sum(worst.values()) * sm.budget
        n_comb = len(points(spec))
        phis = allowed_phis(spec)
        counts = {"combinations": n_comb,
                  "sampling": f"adaptive: {sm.budget} trials per combination in rounds of "
                              f"{sm.batch}, φ̄ chosen from {phis[0]:g}–{phis[-1]:g} in steps of "
                              f"{sm.phi.step:g} ({len(phis)} values)"
                              + (f"; stops early once both CI widths ≤ {sm.target_width:g}"
                                 if sm.target_width else ""),
                  "trials": f"at most {n_comb * sm.budget}"}
    else:
        counts = {"grid points": len(pts), "trials per point": spec.trials,
                  "trials": len(pts) * spec.trials}
    info = {
        "campaign": spec.name, "model": spec.model,
        "dimensions": " × ".join(f"{'+'.join(g)}({len(grid_values(spec)[g[0]])})" for g in dims(spec))
                      + (" × phi(adaptive)" if adaptive else ""),
        **counts,
        "estimated cost": (f"{'at most ' if adaptive else ''}{total_cost:.3g} s "
                           f"({total_cost / 3600:.3g} h) of trial time"
                           + (f"; {model.COST_BASIS}" if getattr(model, "COST_BASIS", "") else "")
                           if have_cost else
                           "not available (no measured step rate for these numerics: "
                           "clog bench accuracy measures the named tiers)"
                           if spec.model != "synthetic-logistic" else "not available"),
    }
    if spec.model == "synthetic-logistic":
        info["note"] = "SYNTHETIC statistical model (not a simulation)"
    else:
        info.update(fidelity_info(spec))
    return info, rows


def column_header(name: str) -> str:
    """A plan column with its units: ``v_mean_si (m s-1)``, ``G_si (Pa m-1)``; grid axes by theirs."""
    from .collect import _derived_units
    from .spec import AXIS_RANGES
    if name in AXIS_RANGES:
        unit = AXIS_RANGES[name][4]
    elif name == "est_trial_s":
        unit = "s"
    elif name in ("P_true", "lbm_steps_estimate", "n_sub") or name.endswith("_lu"):
        unit = "1"
    else:
        unit = _derived_units(name)
    return name if unit == "1" else f"{name} ({unit})"


def n_sub_lines(spec: CampaignSpec, rows: list[dict]) -> list[str]:
    """One line per distinct reason n_sub was chosen, naming a grid point it holds at."""
    groups: dict = {}
    for row in rows:
        if "n_sub_reason" in row:
            groups.setdefault(row["n_sub_reason"], []).append(row)
    out = []
    for reason, members in groups.items():
        first = ", ".join(f"{a}={members[0][a]:g}" for a in spec.grid)
        where = ("at every grid point" if len(members) == len(rows)
                 else f"at {first}" + (f" and {len(members) - 1} more grid point(s)"
                                       if len(members) > 1 else ""))
        out.append(f"n_sub {members[0].get('n_sub', '?')} {where}: {reason}")
    return out


def fidelity_info(spec: CampaignSpec) -> dict:
    """The tier, its numerics, its measured budget (or "not measured") and whether the scene is
    the paper's or reduced, as ``clog plan`` prints them."""
    from .collect import fidelity_attrs
    sc = spec.scene
    fa = fidelity_attrs(spec)
    differs = scene_differences(sc)
    return {
        "fidelity": (f"{sc.fidelity} (tier)" if sc.fidelity != "custom" else "custom (numerics set by the scene)"),
        "numerics": f"d/δx {sc.resolution}, {sc.collision.upper()} τ {sc.tau:g}, {sc.precision}"
                    + (f", calibrated hydrodynamic radius (ΔR {fa['numerics_radius_offset_lu']:+.3f} δx)"
                       if "numerics_radius_offset_lu" in fa else ""),
        "fidelity budget": _budget_text(fa["fidelity_budget"]),
        "scene": ("the paper's scene" if not differs else "REDUCED: " + "; ".join(differs)),
    }


def power_cases(spec: CampaignSpec, phi50: float | None, width: float | None) -> list[dict]:
    """The truths ``clog plan --power`` simulates: [{"label", "phi50", "width"}].

    ``--phi50``/``--width`` override; otherwise a synthetic campaign's own ``synthetic:`` block
    is used, evaluated at every combination of the other axes (one case per distinct φ̄50, s).
    """
    for name, v in (("--phi50", phi50), ("--width", width)):
        if v is not None and not (v > 0 if name == "--width" else 0 <= v <= 1):
            raise CampaignError(name, "must be > 0" if name == "--width"
                                else "must lie in [0, 1] (a solid fraction)")
    if spec.synthetic is None and (phi50 is None or width is None):
        raise CampaignError("--phi50", "give --phi50 and --width (a guessed φ̄50 and logistic "
                            "width s): this campaign has no synthetic: block to take them from")
    if phi50 is not None and width is not None:
        return [{"label": "", "phi50": float(phi50), "width": float(width)}]
    from .models.synthetic import _value
    cases: dict = {}
    others = [g for g in dims(spec) if "phi" not in g]
    for p in points(spec):
        key = (float(phi50) if phi50 is not None else _value(spec.synthetic.phi50, p.params),
               float(width) if width is not None else _value(spec.synthetic.width, p.params))
        label = ", ".join(f"{a}={p.params[a]:g}" for g in others for a in g)
        cases.setdefault(key, []).append(label)
    return [{"label": "; ".join(dict.fromkeys(labels)) if len(cases) > 1 else "",
             "phi50": k[0], "width": k[1]} for k, labels in cases.items()]


def power_table(spec: CampaignSpec, phi50: float | None, width: float | None, n_rep: int = 200,
                n_boot: int = 200) -> list[dict]:
    """Expected CI widths of φ̄5/φ̄95 against trials per φ̄ (analysis.power), one table per case
    of :func:`power_cases`: [{"label", "phi50", "width", "table": DataFrame}]."""
    try:
        from analysis.power import power_table as _power
    except ImportError:
        raise CampaignError("--power", "the analysis package is not installed") from None
    from .spec import allowed_phis, is_adaptive
    if is_adaptive(spec):
        from analysis.adaptive_sim import compare
        sm = spec.sampling
        return [dict(c, compare=compare(c["phi50"], c["width"], allowed_phis(spec), sm.budget,
                                        sm.batch, n_rep=n_rep, n_boot=n_boot))
                for c in power_cases(spec, phi50, width)]
    phis = grid_values(spec)["phi"]
    if len(phis) < 2:
        raise CampaignError("grid.phi", "--power needs at least two φ̄ values")
    trials = sorted({10, 20, 40, spec.trials})
    return [dict(c, table=_power(c["phi50"], c["width"], phis, trials, n_rep=n_rep, n_boot=n_boot))
            for c in power_cases(spec, phi50, width)]


def _half(width: float, frac_open: float) -> str:
    if width != width:
        return "no CI (no simulated campaign could be fitted)"
    if frac_open >= 0.5:
        return f"UNBOUNDED (in {100 * frac_open:.0f} % of campaigns)"
    txt = f"± {width / 2:.2g}"
    return txt + (f" (unbounded in {100 * frac_open:.0f} %)" if frac_open >= 0.005 else "")


def adaptive_power_summary(spec: CampaignSpec, results: list[dict]) -> str:
    """``clog plan --power`` of an adaptive campaign: the paper's grid against the adaptive
    design at the same number of trials, per case."""
    sm = spec.sampling
    n_rep = results[0]["compare"]["grid"]["n_rep"] if results else 0
    lines = [f"{spec.name}: expected 95 % CI of φ̄5 and φ̄95 (half of the median width), the "
             f"paper's grid against adaptive sampling (rounds of {sm.batch}) at the same trials",
             "SYNTHETIC planning estimate: logistic truth P = 1/(1 + exp(−(φ̄ − φ̄50)/s)), "
             f"{n_rep} simulated campaigns per design; no simulation was run"]
    for r in results:
        c = r["compare"]
        head = f"{r['label']}: " if r["label"] else ""
        lines.append(f"{head}φ̄50 {r['phi50']:g}, s {r['width']:g} → true φ̄5 {c['truth'][0]:.3g}, "
                     f"φ̄95 {c['truth'][1]:.3g}; {c['n_trials']} trials")
        for name, d, what in (("grid", c["grid"], f"{len(c['grid_phis'])} φ̄ × 10 trials, "
                               f"{c['grid_phis'][0]:g}–{c['grid_phis'][-1]:g}"),
                              ("adaptive", c["adaptive"], f"φ̄ from {sm.phi.start:g}–{sm.phi.stop:g}")):
            lines.append(f"  {name:<8} ({what}) → φ̄5 ± {d['phi5_width'] / 2:.2g} "
                         f"(coverage {100 * d['phi5_coverage']:.0f} %), φ̄95 ± "
                         f"{d['phi95_width'] / 2:.2g} (coverage {100 * d['phi95_coverage']:.0f} %)")
    lines.append("grid: the paper's rule, equally spaced between the largest φ̄ with P ≤ 0.01 and "
                 "the smallest with P ≥ 0.99 of the guessed truth (told where the transition is); "
                 "adaptive: starts from nothing. ± : half the median 95 % CI width (clipped to 0–0.36).")
    return "\n".join(lines)


def power_summary(spec: CampaignSpec, results: list[dict]) -> str:
    """``clog plan --power`` in words: "10 trials per φ̄ → φ̄5 ± 0.03, φ̄95 ± 0.03" per case."""
    if results and "compare" in results[0]:
        return adaptive_power_summary(spec, results)
    phis = grid_values(spec)["phi"]
    first = results[0]["table"] if results else None
    lines = [f"{spec.name}: expected 95 % CI of φ̄5 and φ̄95 (half of the median width) against "
             f"trials per φ̄, at the planned φ̄ {min(phis):g}–{max(phis):g} ({len(phis)} values)",
             "SYNTHETIC planning estimate: logistic truth P = 1/(1 + exp(−(φ̄ − φ̄50)/s)), "
             f"{int(first['n_rep'].iloc[0]) if first is not None else 0} simulated campaigns per "
             "row; no simulation was run"]
    for r in results:
        df = r["table"]
        t = df.iloc[0]
        head = f"{r['label']}: " if r["label"] else ""
        lines.append(f"{head}φ̄50 {r['phi50']:g}, s {r['width']:g} → true φ̄5 {t.true_phi5:.3g}, "
                     f"φ̄95 {t.true_phi95:.3g}")
        for name in ("phi5", "phi95"):
            flag = t[f"true_{name}_flag"]
            sub = "φ̄5" if name == "phi5" else "φ̄95"
            if flag == "censored":
                lines.append(f"  note: the true {sub} {t['true_' + name]:.3g} lies beyond the "
                             "physical φ̄ range 0–0.36: no campaign can measure it")
            elif flag == "extrapolated":
                lines.append(f"  note: the true {sub} {t['true_' + name]:.3g} lies outside the "
                             "planned φ̄ values: its estimate would be an extrapolation")
        for _, row in df.iterrows():
            lines.append(f"  {int(row.trials_per_phi):>3d} trials per φ̄ ({int(row.n_trials)} trials)"
                         f" → φ̄5 {_half(row.phi5_ci_width_median, row.phi5_frac_unbounded)}, "
                         f"φ̄95 {_half(row.phi95_ci_width_median, row.phi95_frac_unbounded)}")
    lines.append("± : half the median 95 % CI width (CIs clipped to the physical 0–0.36); "
                 "unbounded: the share of simulated campaigns whose CI runs past 0–0.36 or to ±∞ "
                 "(UNBOUNDED: most of them; plan more trials or other φ̄). All columns: --json FILE.")
    return "\n".join(lines)


def power_json(spec: CampaignSpec, results: list[dict]) -> dict:
    """The full ``--power`` tables (every column of analysis.power.power_table) as JSON data."""
    import math

    def clean(v):
        if isinstance(v, float) and not math.isfinite(v):
            return None if math.isnan(v) else ("inf" if v > 0 else "-inf")
        return v.item() if hasattr(v, "item") else v

    if results and "compare" in results[0]:
        return {"campaign": spec.name, "synthetic_estimate": True, "sampling": "adaptive",
                "cases": [{"label": r["label"], "phi50": r["phi50"], "width": r["width"],
                           "n_trials": r["compare"]["n_trials"],
                           "grid_phis": r["compare"]["grid_phis"],
                           "grid": r["compare"]["grid"], "adaptive": r["compare"]["adaptive"]}
                          for r in results]}
    return {"campaign": spec.name, "synthetic_estimate": True,
            "note": "synthetic-logistic planning estimate; no simulation was run; widths of the "
                    "CIs clipped to 0-0.36; *_frac_unbounded: share of CIs running past 0-0.36 "
                    "or to +-inf",
            "cases": [{"label": r["label"], "phi50": r["phi50"], "width": r["width"],
                       "rows": [{k: clean(v) for k, v in row.items()}
                                for row in r["table"].to_dict("records")]} for r in results]}


def _budget_text(text: str) -> str:
    """The budget entry in one readable line (errors, s per step, projected paper-trial hours)."""
    import json
    try:
        b = json.loads(text)
    except ValueError:
        return text
    units = b.get("error_units", {})
    errs = ", ".join(f"{k} {v:.3g}" + (f" ({units[k]})" if k in units else "")
                     for k, v in b.get("errors", {}).items())
    return (f"measured errors: {errs}; {b.get('seconds_per_step', float('nan')):.3g} s per LBM step "
            f"and {b.get('projected_trial_hours', float('nan')):.3g} h projected for the paper's "
            "reference trial at this tier (clog bench accuracy)")
