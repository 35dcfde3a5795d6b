"""Stability cases 1–5, coupled trials of reduced scenes: Ad_w = 70 with particles in the primary
minimum (and its sub-stepped DEM-only check), the fastest (St 0.84), densest and tightest scenes,
and TRT at τ = 0.51."""
from __future__ import annotations

import math
import time

import numpy as np

from solver import dlvo as _dlvo
from solver.trial.run import Scene, Trial
from solver.trial import health as _health
from solver.dem import make_state
from solver.dem.substep import choose_n_sub
from ..registry import Record as _Record, register
from .monitor import (
    GROUP, REDUCED, Record, WELL_EDGE_SIGMA, _refusal, _run_monitored, _trial_record)


# ---------------------------------------------------------------------------------------------
# 1. Ad_w = 70: stiff DLVO, particles in the primary minimum
# ---------------------------------------------------------------------------------------------


def _place_in_primary_minimum(trial: Trial, n_per_wall: int):
    """Put ``n_per_wall`` particles on each recessed plane at the DLVO force minimum ζ_min
    (inside the primary well), at rest, between the ridges and downstream of the injection."""
    sc = trial.scene
    A = trial.scene.derived["A132"]
    d, R = trial.d, trial.R
    zmin = _dlvo.zeta_of_max_adhesion("wall", A, d, **_dlvo_kw(sc.dlvo))
    boxes = trial.obstacles_si
    h, l = trial.region.h, trial.cell.nz * trial.units.dx_si
    pos = []
    for wall, x in enumerate((R + zmin, trial.x_hi - R - zmin)):
        # 1.2 d apart along z, the upper wall's row offset by 0.6 d (no pair overlap across w)
        cand = np.arange(0.3 * l + 0.6 * d * wall, 0.9 * l, 1.2 * d)
        k = 0
        for z in cand:
            if k == n_per_wall:
                break
            p = np.array([[x, 0.5 * h, z]])
            gap_box = _health.max_overlaps(p, R + 2 * _dlvo.CUTOFF, h, -1.0, 1.0, boxes)[2]
            if gap_box > 0:
                continue
            pos.append(p[0])
            k += 1
    pos = np.array(pos)
    trial.system.add_particles(make_state(pos, R, sc.material().density))
    trial.watch = len(pos)
    return zmin


def _dlvo_kw(c):
    return {"kappa": c.kappa, "permittivity": c.permittivity, "psi": c.psi, "sigma": c.sigma,
            "cutoff": c.cutoff, "inner_ramp": c.inner_ramp}


@register(GROUP, quick=False)
def adhesion_70(ad_w=70.0, St=0.025, phi=0.1, steps=6000, n_per_wall=3, seed=1,
                below_steps=600, reduced=None) -> list[_Record]:
    """Ad_w = 70 (stiff DLVO wall, A132 = 18.4e-21 J at St = 0.025, d = 5 µm: table 1's largest
    Hamaker constant), ``n_per_wall`` particles started at rest in the primary minimum of each
    recessed plane plus injection at φ̄ = 0.1.

    Reduced: d/δx = 5, h/d = 4, l/d = 10, ``steps`` = 6000 LBM steps (≈ 2.6 D̄); full case: the
    paper cell (d/δx = 10, h/d = 15, l/d = 20) to D̄ = 200. Pass: the trial runs its horizon
    (bounded energy, no NaN, overlap < 5 % d, mass drift ≤ 1e-6) and the wall particles stay in
    the well (largest wall gap < 2.4σ, the edge of the primary well used by the DEM hard cases;
    a negative gap is Hertz contact with the wall, allowed: the ramped DLVO force stays
    attractive down to ζ = 0, so a particle in the minimum rests on the wall, its overlap
    covered by the 5 % bound). The same trial with the
    system's n_sub forced to 1 (the paper's rule at Ad_w ≥ 70; ω δt ≫ 2 at this coarse δt) is run
    ``below_steps`` steps as the below-the-bound comparison, and with 4 × the chosen n_sub as the
    converged reference. The wall particles start at the force minimum and land on the wall
    (Hertz contact) within those steps; the deepest penetration must agree with the reference
    to 10 % at the chosen n_sub, and n_sub = 1 must fail: leave the well, fail a check, or miss
    the reference penetration by > 50 % (the record requires that failure: otherwise the bound
    would not be shown to matter here). The trial's own health checks do not see this error
    (the penetrations are ≪ 5 % d): it shows only in the wall gap (sampled at the health
    checks, every 20 steps, the same instants in all three runs).

    The single-sphere comparison below/at the bound is :func:`adhesion_70_substep`.
    """
    red = dict(REDUCED, **(reduced or {}))
    sc = Scene(Ad_w=ad_w, St=St, phi=phi, stop_D=1e6, **red)
    zmin_box = {}

    def prep(trial):
        zmin_box["z"] = _place_in_primary_minimum(trial, n_per_wall)

    res = _run_monitored(sc, seed, steps, prep)
    in_well = res["watch_gap_sigma_max"] < WELL_EDGE_SIGMA
    res["zeta_start_sigma"] = zmin_box["z"] / sc.dlvo.sigma

    def prep_below(trial):
        prep(trial)
        trial.system.n_sub = 1

    bel = _run_monitored(sc, seed, below_steps, prep_below)

    def prep_ref(trial):
        prep(trial)
        trial.system.n_sub = 4 * int(sc.derived["n_sub"])

    ref = _run_monitored(sc, seed, below_steps, prep_ref)
    pen = {k: -min(r["watch_gap_sigma_min"], 0.0) for k, r in (("ref", ref), ("below", bel), ("chosen", res))}
    # the first landing on the wall is in the first `below_steps`: the deepest Hertz penetration
    # of the chosen n_sub must agree with 4× n_sub (converged), n_sub = 1 must not
    chosen_converged = abs(pen["chosen"] - pen["ref"]) <= 0.1 * max(pen["ref"], 1e-3)
    below_wrong = abs(pen["below"] - pen["ref"]) > 0.5 * max(pen["ref"], 1e-3)
    below_failed = (not bel["ok"] or not bel["watch_gap_sigma_max"] < WELL_EDGE_SIGMA or below_wrong)
    below = {k: bel[k] for k in ("status", "end_reason", "steps", "ran_horizon", "energy_bounded",
                                 "particle_speed_max_over_v", "overlap_pair_max_d",
                                 "overlap_wall_max_d", "watch_gap_sigma_min", "watch_gap_sigma_max",
                                 "wall_s")}
    below["n_sub"] = 1
    reference = {k: ref[k] for k in ("status", "end_reason", "watch_gap_sigma_min",
                                     "watch_gap_sigma_max", "wall_s")}
    reference["n_sub"] = 4 * int(sc.derived["n_sub"])
    res["ok"] = bool(res["ok"] and in_well and chosen_converged and below_failed)
    out = [_trial_record("adhesion70_trial", res, {"in_well": bool(in_well),
                                                   "below_bound_n_sub1": below,
                                                   "reference_4x_n_sub": reference,
                                                   "wall_penetration_sigma": pen,
                                                   "chosen_converged": bool(chosen_converged),
                                                   "below_bound_failed": bool(below_failed)})]

    return out


@register(GROUP, quick=True)
def adhesion_70_substep(ad_w=70.0, pull=0.6, dem_n_lbm=100_000) -> _Record:
    """Ad_w = 70 below and at the n_sub bound: the DEM engineer's single-sphere case
    (:func:`solver.verification.dem.hard_case_run`: A132 = 18.7e-21 J, d = 5 µm, the paper's LBM
    step at d/δx = 10, vacuum) of a particle held in the primary minimum against a pull of
    ``pull`` F_a (its equilibrium sits where the DLVO force is stiffest, ≈ 1070 N/m), run
    ``dem_n_lbm`` LBM steps at the paper's n_sub = 1 (ω δt ≈ 2.9 > 2) and at the solver's
    chosen n_sub (DLVO-curvature bound). Pass: n_sub = 1 is unstable (energy growth above 1e-3 of
    the well depth, or thrown out of the well ζ > 2.4σ) and the chosen n_sub is stable. Not
    reduced (one sphere: the paper's full horizon is cheap)."""
    from ..dem import hard_case_run, lbm_dt, stokes_coeff, HARD_HAMAKER
    # below the bound vs at the chosen n_sub (single sphere, paper LBM step)
    fa = _dlvo.max_adhesion_force("wall", HARD_HAMAKER, 5e-6)
    v = fa / (ad_w * stokes_coeff())
    n_sub, reason = choose_n_sub(ad_w, lbm_dt(), 5e-6, v, hamaker_wall=HARD_HAMAKER)
    t0 = time.perf_counter()
    at = hard_case_run(n_sub, pull=pull, n_lbm=dem_n_lbm)
    below = hard_case_run(1, pull=pull, n_lbm=dem_n_lbm)
    wall = time.perf_counter() - t0

    def stable(r):
        return bool(r["finite"] and r["zeta_max_sigma"] < 2.4 and r["energy_growth_J"] <= 1e-3 * r["depth_J"])

    ok = stable(at) and not stable(below)
    out = [Record(f"adhesion70_pull{pull:g}_nsub", at["energy_growth_J"] / at["depth_J"], 0.0, 1e-3,
                      "energy growth / well depth at chosen n_sub", ok,
                      {"n_sub": n_sub, "n_sub_reason": reason, "n_lbm": dem_n_lbm,
                       "at_chosen": at, "stable_at_chosen": stable(at),
                       "n_sub1": below, "stable_at_n_sub1": stable(below),
                       "n_sub1_energy_growth_over_depth": below["energy_growth_J"] / below["depth_J"]
                       if below["finite"] else math.inf, "wall_s": wall})]
    return out[0]


# ---------------------------------------------------------------------------------------------
# 2.–5. fastest, densest, tightest, TRT τ = 0.51
# ---------------------------------------------------------------------------------------------


@register(GROUP, quick=False)
def stokes_084(St=0.84, phi=0.1, steps=3000, seed=2, resolution=10, h_d=2.0, l_d=10.0,
               coarse_resolution=5) -> list[_Record]:
    """St = 0.84 (fastest of the paper; ⟨v⟩ = 0.43 m/s). The lattice Mach number of the Poiseuille
    peak 1.5⟨v⟩ grows as δx (δt ∝ δx²): at d/δx = 10 it is 0.094 (runs), at d/δx = 5 it would be
    0.19 > 0.1, so that scene is refused (second record, reason naming St).

    Reduced: d/δx = 10 but h/d = 2, l/d = 10, ``steps`` = 3000 (≈ 12 D̄); full: h/d = 15, l/d = 20,
    D̄ = 200."""
    sc = Scene(St=St, phi=phi, resolution=resolution, h_d=h_d, l_d=l_d, stop_D=1e6, health_every=20)
    res = _run_monitored(sc, seed, steps)
    return [_trial_record("St0.84_trial", res),
            _refusal("St0.84_coarse_refused",
                     lambda: Scene(St=St, phi=phi, resolution=coarse_resolution, h_d=h_d, l_d=l_d),
                     "St")]


@register(GROUP, quick=False)
def densest(phi=0.36, w_d=1.8, steps=8000, seed=3, reduced=None) -> _Record:
    """φ̄ = 0.36 (densest of the paper, the injection cap), St = 0.1, w/d = 1.8.

    Reduced: d/δx = 5, h/d = 4, l/d = 10, ``steps`` = 8000 (≈ 14 D̄: the first particles reach the outlet); full: paper cell to
    D̄ = 200. Many contacts at once: n_sub from the contact-time bound."""
    red = dict(REDUCED, **(reduced or {}))
    sc = Scene(phi=phi, w_d=w_d, stop_D=1e6, **red)
    return _trial_record("phi0.36_trial", _run_monitored(sc, seed, steps))


@register(GROUP, quick=False)
def tightest(w_d=1.2, phi=0.2, steps=8000, seed=4, reduced=None) -> _Record:
    """w/d = 1.2 (tightest of the paper; the ridged gap w = 1.2 d leaves 0.2 d), St = 0.1,
    φ̄ = 0.2 (clogs fast: particles jam against the ridges).

    Reduced: d/δx = 5 (w = 6 nodes), h/d = 4, l/d = 10, ``steps`` = 8000; full: paper cell to
    D̄ = 200 or clog."""
    red = dict(REDUCED, **(reduced or {}))
    sc = Scene(phi=phi, w_d=w_d, stop_D=1e6, **red)
    return _trial_record("w1.2_trial", _run_monitored(sc, seed, steps))


@register(GROUP, quick=True)
def trt_tau051(tau=0.51, phi=0.2, steps=12000, seed=5, reduced=None) -> list[_Record]:
    """TRT (Λ = 3/16) at τ = 0.51 (ν* = 1/300: 50× the steps of τ = 1 per D̄), St = 0.1, φ̄ = 0.2;
    and τ = 0.5 refused (reason naming tau).

    Reduced: d/δx = 5, h/d = 4, l/d = 10, ``steps`` = 12000 LBM steps (only ≈ 0.5 D̄: the particles
    injected travel ≈ 0.5 d); full: paper cell to D̄ = 200 (≈ 6·10⁶ steps at d/δx = 10)."""
    red = dict(REDUCED, **(reduced or {}))
    sc = Scene(collision="trt", tau=tau, phi=phi, stop_D=1e6, **red)
    res = _run_monitored(sc, seed, steps)
    return [_trial_record("trt_tau0.51_trial", res),
            _refusal("trt_tau0.5_refused", lambda: Scene(collision="trt", tau=0.5, **red), "tau")]
