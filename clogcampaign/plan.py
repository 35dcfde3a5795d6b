"""``clog plan``: grid points, trials, derived parameters and (when known) cost of a campaign."""
from __future__ import annotations

from .errors import CampaignError
from .expand import points
from .models import get_model
from .spec import CampaignSpec, dims, grid_values, scene_differences


def derive_all(spec: CampaignSpec) -> list[dict]:
    model = get_model(spec.model)
    return [model.derive(spec, p.params) for p in points(spec)]


def plan_table(spec: CampaignSpec) -> tuple[dict, list[dict]]:
    pts = points(spec)
    model = get_model(spec.model)
    rows = []
    total_cost = 0.0
    have_cost = True
    for p in pts:
        row = dict(p.params)
        derived = model.derive(spec, p.params)
        row.update({k: v for k, v in derived.items() if k not in row})
        cost = getattr(model, "cost_seconds", None)
        if cost is not None:
            c = cost(spec, p.params, derived)
            row["est_trial_s"] = c
            total_cost += c * spec.trials
        else:
            have_cost = False
        rows.append(row)
    info = {
        "campaign": spec.name, "model": spec.model,
        "dimensions": " × ".join(f"{'+'.join(g)}({len(grid_values(spec)[g[0]])})" for g in dims(spec)),
        "grid points": len(pts), "trials per point": spec.trials, "trials": len(pts) * spec.trials,
        "estimated cost": (f"{total_cost:.3g} core-seconds" if have_cost
                           else "not available (the model provides no cost model yet)"),
    }
    if spec.model == "synthetic-logistic":
        info["note"] = "SYNTHETIC statistical model (not a simulation)"
    else:
        info.update(fidelity_info(spec))
    return info, rows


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


def power_table(spec: CampaignSpec, phi50: float | None, width: float | None):
    """Expected CI widths of φ̄5/φ̄95 against trials per φ̄ (analysis.power)."""
    try:
        from analysis.power import power_table as _power
    except ImportError:
        raise CampaignError("--power", "the analysis package has no power module yet") from None
    if spec.synthetic is not None:
        s = spec.synthetic
        phi50 = phi50 if phi50 is not None else (s.phi50 if isinstance(s.phi50, (int, float)) else None)
        width = width if width is not None else (s.width if isinstance(s.width, (int, float)) else None)
    if phi50 is None or width is None:
        raise CampaignError("--phi50", "give --phi50 and --width (guessed φ̄50 and logistic width)")
    if width <= 0:
        raise CampaignError("--width", "must be > 0")
    phis = grid_values(spec)["phi"]
    trials = sorted({10, 20, 40, spec.trials})
    return _power(phi50, width, phis, trials)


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
