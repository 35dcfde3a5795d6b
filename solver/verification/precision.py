"""Single precision (f32 populations) against the bars a tier must clear before it may use it
(group ``stability``; both cases are long, so neither is in ``clog verify --quick``).

f32 gives the verification errors of f64 to 1e-5 (the LBM and coupled cases), but a trial runs
for 10⁵–10⁶ steps, so before a tier runs in f32 two things are measured:

* :func:`f32_mass_drift` — the largest relative drift of the fluid mass Σρ over a full-length
  trial (``steps`` = 5·10⁵ LBM steps) of a reduced, non-clogging scene in f32, read at every
  health check. Bar: ≤ 1e-6, the bound the trial itself applies to f64 (``MASS_DRIFT_MAX``). The
  populations are stored shifted (f_i − w_i, ρ − 1 summed) so the round-off is relative to the
  deviation from rest, not to ρ ≈ 1; the scheme conserves mass exactly, so any drift is round-off.
* :func:`f32_outcomes` — ``n_seeds`` = 20 trials of a reduced clogging scene near P = ½ (the
  demo campaign's scene at φ̄ 0.24: screening numerics, h/d 6, l/d 12, three ridge pairs,
  D̄ 50, St 0.3), each run in f64 and in f32 with the same seed. Bar: every seed has the same
  outcome (clogged or not) and, where both clogged, D̄ at the clog within 1 % (relative).
  Measured (docs/precision-records.json): this scene clogged in all 20 seeds in both precisions
  (P ≈ 1 at D̄ 50, not ½), so the bar tests D̄ at the clog.

* :func:`f64_perturbed_outcomes` — the control of the second bar (report only): the same
  seeds and rule, f64 against f64 with St changed by a relative 1e-12, far below f32's round-off.
  A suspension of colliding particles amplifies any perturbation, so if this control also moves
  D̄ at the clog by more than 1 %, the trajectory-level bar measures that amplification, not the
  precision, and cannot be met by any arithmetic.

Both are measured, not assumed: a tier switches to f32 only if both pass, and the records say
by how much each passed or failed.
"""
from __future__ import annotations

import time

from solver.trial.run import MASS_DRIFT_MAX, Scene, run_trial
from .registry import register
from .stability.monitor import GROUP, Record, _run_monitored

MASS_DRIFT_BAR = MASS_DRIFT_MAX["f64"]          # 1e-6 relative
D_CLOG_REL_TOL = 0.01
#: reduced non-clogging scene (w/d 3 at φ̄ 0.05 never arrests in it) for the long mass record
DRIFT_SCENE = dict(w_d=3.0, phi=0.05, St=0.3, resolution=5, h_d=4.0, l_d=10.0, health_every=500,
                   stop_D=1e6)
#: the demo campaign's reduced scene at its φ̄ nearest P = ½
OUTCOME_SCENE = dict(w_d=1.8, phi=0.24, St=0.3, resolution=6, h_d=6.0, l_d=12.0, ridge_count=3,
                     stop_D=50.0)


@register(GROUP, quick=False)
def f32_mass_drift(steps=500_000, seed=7, scene=None) -> Record:
    """Largest relative fluid-mass drift over ``steps`` LBM steps of a reduced scene in f32
    (module docstring); passes at ≤ 1e-6 with the horizon reached."""
    sc = Scene(precision="f32", **dict(DRIFT_SCENE, **(scene or {})))
    res = _run_monitored(sc, seed, steps)
    drift = res["mass_drift_max"]
    ok = res["ran_horizon"] and res["checks"] > 0 and drift <= MASS_DRIFT_BAR
    return Record("f32_mass_drift", drift, 0.0, MASS_DRIFT_BAR, "relative mass drift (max)", ok,
                  {**res, "bar": MASS_DRIFT_BAR})


def compare_outcomes(a, b, rel_tol=D_CLOG_REL_TOL) -> dict:
    """Whether trial results ``a`` (f64) and ``b`` (f32) of one seed agree: the same status, the
    same clogged flag and, where both clogged, |D_clog,b / D_clog,a − 1| ≤ ``rel_tol``."""
    same_status = a.status == b.status == "done"
    same_outcome = same_status and bool(a.clogged) == bool(b.clogged)
    d_rel = abs(b.D_clog / a.D_clog - 1.0) if (same_outcome and a.clogged) else 0.0
    return {"status": [a.status, b.status], "clogged": [bool(a.clogged), bool(b.clogged)],
            "D_clog": [float(a.D_clog), float(b.D_clog)] if a.clogged or b.clogged else None,
            "D_clog_rel_diff": float(d_rel),
            "agree": bool(same_outcome and d_rel <= rel_tol)}


@register(GROUP, quick=False)
def f32_outcomes(n_seeds=20, scene=None, first_seed=1) -> Record:
    """``n_seeds`` paired f64/f32 trials of a reduced clogging scene (module docstring); value =
    the number of seeds that disagree (reference 0, tolerance 0)."""
    base = dict(OUTCOME_SCENE, **(scene or {}))
    t0 = time.perf_counter()
    rows = []
    for seed in range(first_seed, first_seed + int(n_seeds)):
        a = run_trial(Scene(precision="f64", **base), seed)
        b = run_trial(Scene(precision="f32", **base), seed)
        rows.append({"seed": seed, **compare_outcomes(a, b),
                     "steps": [int(a.steps), int(b.steps)]})
    bad = [r["seed"] for r in rows if not r["agree"]]
    clogged = sum(r["clogged"][0] for r in rows)
    d_rel = [r["D_clog_rel_diff"] for r in rows if r["clogged"] == [True, True]]
    return Record("f32_outcomes", len(bad), 0.0, 0.0, "seeds disagreeing (f32 vs f64)", not bad,
                  {"n_seeds": int(n_seeds), "disagreeing_seeds": bad, "f64_clogged": int(clogged),
                   "D_clog_rel_diff_max": max(d_rel) if d_rel else None,
                   "D_clog_rel_tol": D_CLOG_REL_TOL, "scene": base, "trials": rows,
                   "wall_s": time.perf_counter() - t0})


@register(GROUP, quick=False)
def f64_perturbed_outcomes(n_seeds=20, scene=None, first_seed=1, rel=1e-12) -> Record:
    """The control of :func:`f32_outcomes` (module docstring): ``n_seeds`` paired f64 trials, the
    second with St × (1 + ``rel``), compared by :func:`compare_outcomes`; value = the number of
    seeds that disagree. Report only: it measures the bar, not the solver."""
    base = dict(OUTCOME_SCENE, **(scene or {}))
    t0 = time.perf_counter()
    rows = []
    for seed in range(first_seed, first_seed + int(n_seeds)):
        a = run_trial(Scene(precision="f64", **base), seed)
        b = run_trial(Scene(precision="f64", **dict(base, St=base["St"] * (1.0 + rel))), seed)
        rows.append({"seed": seed, **compare_outcomes(a, b),
                     "steps": [int(a.steps), int(b.steps)]})
    bad = [r["seed"] for r in rows if not r["agree"]]
    d_rel = [r["D_clog_rel_diff"] for r in rows if r["clogged"] == [True, True]]
    rec = Record("f64_perturbed_outcomes", len(bad), 0.0, 0.0,
                 f"seeds disagreeing (f64 vs f64 with St x (1 + {rel:g}))", True,
                 {"n_seeds": int(n_seeds), "rel_perturbation_St": rel, "disagreeing_seeds": bad,
                  "D_clog_rel_diff_max": max(d_rel) if d_rel else None,
                  "D_clog_rel_diff_median": sorted(d_rel)[len(d_rel) // 2] if d_rel else None,
                  "D_clog_rel_tol": D_CLOG_REL_TOL, "scene": base, "trials": rows,
                  "wall_s": time.perf_counter() - t0})
    rec.report_only = True
    rec.note = (f"control: {len(bad)} of {n_seeds} seeds move by more than the f32 bar's "
                f"{D_CLOG_REL_TOL:.0%} under a {rel:g} relative change of St in f64")
    return rec


__all__ = ["f32_mass_drift", "f32_outcomes", "f64_perturbed_outcomes", "compare_outcomes", "MASS_DRIFT_BAR",
           "D_CLOG_REL_TOL", "DRIFT_SCENE", "OUTCOME_SCENE"]
