"""The PSM weighting and solid-operator variants side by side: the Zick & Homsy sphere-array drag
(:func:`solver.verification.sphere_array.sphere_drag`, full size, linear ε) at d/δx 6, 8, 10, BGK τ 1, for
the weightings B2 (Noble & Torczynski 1998, the paper's) and B1 (B = ε) and the solid operators
NEBB (the paper's) and SC3 (Owen et al. 2011: the solid velocity in both equilibria), over the
tabulated solid fractions c 0.027–0.216, and whether each survives a small-box coupled trial
(freely moving particles). Definitions: :mod:`solver.lbm.psm` (weightings),
:mod:`solver.lbm.psm_node` (operators). No I/O; ``clog bench accuracy --psm-variants`` runs it and
puts the rows on the speed-vs-error page.
"""
from __future__ import annotations

import time

from solver.errors import ParameterError
from solver.lbm.fluid import SOLID_OPERATORS
from solver.lbm.psm import WEIGHTINGS

#: (weighting, solid operator), the paper's first
VARIANTS = (("B2", "nebb"), ("B1", "nebb"), ("B2", "sc3"), ("B1", "sc3"))
RESOLUTIONS = (6, 8, 10)
SOLID_FRACTIONS = (0.027, 0.064, 0.125, 0.216)
TAU = 1.0
COLLISION = "bgk"


def variant_drag(resolution: int, weighting: str, solid_operator: str, c: float) -> dict:
    """One sphere-array drag run of a variant: {"resolution", "weighting", "solid_operator", "c",
    "error" (K/K_ZH − 1), "K", "K_ZH", "steps", "force_balance", "u_solid_over_U", "wall_s"}."""
    from .sphere_array import sphere_drag
    if weighting not in WEIGHTINGS:
        raise ParameterError("psm_weighting", f"must be one of {', '.join(WEIGHTINGS)}, got {weighting!r}")
    if solid_operator not in SOLID_OPERATORS:
        raise ParameterError("solid_operator", f"must be one of {', '.join(SOLID_OPERATORS)}, "
                                               f"got {solid_operator!r}")
    t0 = time.perf_counter()
    rec = sphere_drag(c, int(resolution), TAU, COLLISION, weighting=weighting,
                      solid_operator=solid_operator)
    det = rec.details
    return {"resolution": int(resolution), "weighting": weighting, "solid_operator": solid_operator,
            "c": float(c), "error": float(det["rel_error"]), "K": float(rec.value),
            "K_ZH": float(rec.reference), "steps": int(det["steps"]),
            "force_balance": float(det["force_balance"]),
            "u_solid_over_U": float(det["u_solid_over_U"]),
            "radius_deficit": float(det["radius_deficit"]),
            "wall_s": time.perf_counter() - t0}


def run_variants(resolutions=RESOLUTIONS, solid_fractions=SOLID_FRACTIONS, variants=VARIANTS,
                 progress=None) -> list[dict]:
    """:func:`variant_drag` over every (variant, resolution, c); ``progress(str)`` per run."""
    out = []
    for w, o in variants:
        for d in resolutions:
            for c in solid_fractions:
                r = variant_drag(d, w, o, c)
                out.append(r)
                if progress:
                    progress(f"psm variant {w}+{o} d/dx={d} c={c:g}: {r['error']:+.4f}")
    return out


#: the small-box coupled trial of :func:`variant_trial` (the golden trial's narrow ridged cell at
#: d/δx 6 with wall and pair adhesion, D̄ 3): whether a variant survives freely moving particles
TRIAL_SCENE = dict(w_d=1.8, phi=0.3, St=0.3, Ad_w=4.0, Ad_p=1.0, resolution=6, h_d=3.0, l_d=6.0,
                   ridge_count=1, stop_D=3.0)
TRIAL_SEED = 7


def variant_trial(weighting: str, solid_operator: str) -> dict:
    """One small-box coupled trial (:data:`TRIAL_SCENE`) of a variant: {"weighting",
    "solid_operator", "status", "failure_reason", "steps", "n_injected", "wall_s"}."""
    from solver.trial.run import Scene, Trial
    t0 = time.perf_counter()
    res = Trial(Scene(**TRIAL_SCENE, psm_weighting=weighting, solid_operator=solid_operator),
                TRIAL_SEED).run()
    return {"weighting": weighting, "solid_operator": solid_operator, "status": res.status,
            "failure_reason": res.failure_reason or "", "steps": int(res.steps),
            "n_injected": int(res.n_injected), "wall_s": time.perf_counter() - t0}


def run_trials(variants=VARIANTS, progress=None) -> list[dict]:
    """:func:`variant_trial` for every variant; ``progress(str)`` per trial."""
    out = []
    for w, o in variants:
        r = variant_trial(w, o)
        out.append(r)
        if progress:
            progress(f"psm variant trial {w}+{o}: {r['status']} after {r['steps']} steps "
                     f"{r['failure_reason']}")
    return out


def summary(records: list[dict]) -> list[dict]:
    """Per variant: max |error| over c at each resolution and over all, ordered best first
    (smallest max |error| over every resolution and c; ties by the mean |error|)."""
    by = {}
    for r in records:
        by.setdefault((r["weighting"], r["solid_operator"]), []).append(r)
    rows = []
    for (w, o), rs in by.items():
        per = {}
        for r in rs:
            per[r["resolution"]] = max(per.get(r["resolution"], 0.0), abs(r["error"]))
        errs = [abs(r["error"]) for r in rs]
        rows.append({"weighting": w, "solid_operator": o, "max_abs_error_by_resolution": per,
                     "max_abs_error": max(errs), "mean_abs_error": sum(errs) / len(errs)})
    rows.sort(key=lambda x: (x["max_abs_error"], x["mean_abs_error"]))
    return rows
