"""Stability cases 8–9, the scene's limits: injection into a region already at the solid-fraction
cap, and a body force above the lattice Mach bound, which must be refused before any step."""
from __future__ import annotations

import math
import time

import numpy as np

from solver.trial.run import Scene
from solver.trial import health as _health
from solver.trial.injection import PHI_CAP, inject, region_solid_fraction
from solver.dem import make_state
from solver.dem.sphere import sphere_volume
from ..registry import Record as _Record, register
from .monitor import GROUP, REDUCED, Record, _refusal, _run_monitored, _trial_record


# ---------------------------------------------------------------------------------------------
# 8. injection into a nearly full region
# ---------------------------------------------------------------------------------------------


def _paper_region(sc: Scene):
    from solver.trial.injection import InjectionRegion
    cell = sc.cell()
    dx = sc.derived["dx_si"]
    return InjectionRegion.channel(cell.w_lu * dx, cell.a_lu * dx, cell.ny * dx, cell.nz * dx,
                                   cell.ridge_boxes * dx)


def _probe_nearly_full(sc: Scene, phi, seed, n_holes=1):
    """Fill ``sc``'s injection region to ``phi`` by random sequential addition, take ``n_holes``
    random particles out (the region is then nearly full: that many short of the target, the
    free space scattered), and call ``inject`` again with its default attempt bound."""
    reg = _paper_region(sc)
    R = 0.5 * sc.d
    vp = float(sphere_volume(R))
    rng = np.random.default_rng(seed)
    full = inject(np.zeros((0, 3)), R, reg, phi, rng)
    keep = np.ones(full.n_inserted, dtype=bool)
    keep[rng.choice(full.n_inserted, size=n_holes, replace=False)] = False
    pos0 = full.positions[keep]
    phi0 = region_solid_fraction(pos0, R, reg)
    t0 = time.perf_counter()
    r = inject(pos0, R, reg, phi, rng)
    wall = time.perf_counter() - t0
    allp = np.concatenate([pos0, r.positions])
    pp, _, pw, _ = _health.max_overlaps(allp, R, reg.h, reg.x_lo, reg.x_hi, reg.obstacles)
    n_missing = max(0, int(math.ceil((phi * reg.volume - phi0 * reg.volume) / vp)))
    max_attempts = 1000 + 500 * n_missing
    ok = (pp <= 0.0 and pw <= 0.0 and r.attempts <= max_attempts
          and r.phi_achieved <= phi + 0.5 * vp / reg.volume + 1e-12
          and (r.saturated == ("nearly full" in r.message))
          and (r.saturated or phi * reg.volume - r.phi_achieved * reg.volume < 0.5 * vp))
    return ok, {"w_d": sc.w_d, "fill_n": full.n_inserted, "fill_phi": full.phi_achieved,
                "fill_attempts": full.attempts, "holes": n_holes, "phi_before": phi0,
                "n_inserted": r.n_inserted, "phi_after": r.phi_achieved, "attempts": r.attempts,
                "max_attempts": max_attempts, "saturated": r.saturated, "message": r.message,
                "overlap_pair_d": pp / sc.d, "overlap_wall_d": pw / sc.d, "wall_s": wall}


@register(GROUP, quick=True)
def injection_probe(phi=PHI_CAP, seed=6, w_ds=(1.8, 1.2)) -> list[_Record]:
    """Injection into a nearly full region, φ̄ = 0.36 (the cap), without a trial: in the paper's
    injection region (h/d = 15, l/d = 20: slab 2 d long) at each w/d of ``w_ds``, filled to 0.36
    by random sequential addition with the default attempt bound (which may itself stop short:
    RSA near jamming), one random particle taken out, one ordinary ``inject`` call. Pass: it ends
    within its attempt bound, inserts only non-overlapping particles (pairs, walls, ridges),
    does not overshoot the target by half a particle, and either reaches the target or reports
    "nearly full" (saturated). Nothing reduced; no DEM step, so no n_sub."""
    out = []
    for k, w in enumerate(w_ds):
        ok, det = _probe_nearly_full(Scene(w_d=w, phi=phi), phi, seed + 100 * k)
        out.append(Record(f"injection_nearly_full_probe_w{w:g}",
                          max(det["overlap_pair_d"], det["overlap_wall_d"]), 0.0, 0.0,
                          "max overlap / d of the injected set", ok, {**det, "n_sub": None,
                          "n_sub_reason": "no DEM step (injection only)"}))
    return out


@register(GROUP, quick=False)
def injection_nearly_full(phi=PHI_CAP, prefill_attempts=200_000, steps=3000, seed=6,
                          reduced=None) -> _Record:
    """A trial at φ̄ = 0.36 whose injection region is prefilled (random sequential addition,
    ``prefill_attempts`` draws) before the first step, run ``steps`` steps: its own injections run
    into the nearly full region (the trial doubles its interval while saturated); it must run
    bounded as the other cases (the no-trial probe is :func:`injection_probe`). Reduced: d/δx =
    5, h/d = 4, l/d = 10 (slab 1 d long), 3000 steps; full: the paper cell to D̄ = 200."""
    red = dict(REDUCED, **(reduced or {}))
    sc = Scene(phi=phi, stop_D=1e6, **red)
    info = {}

    def prep(trial):
        rng = np.random.default_rng(seed + 1000)
        r = inject(np.zeros((0, 3)), trial.R, trial.region, phi, rng, max_attempts=prefill_attempts)
        v = trial.system.local_fluid_velocity_si(r.positions, trial.R)
        trial.system.add_particles(make_state(r.positions, trial.R, sc.material().density, velocity=v))
        info["prefill_phi"] = r.phi_achieved
        info["prefill_n"] = r.n_inserted

    res = _run_monitored(sc, seed, steps, prep)
    return _trial_record("injection_nearly_full_trial", res, info)


# ---------------------------------------------------------------------------------------------
# 9. a body force above the lattice Mach bound
# ---------------------------------------------------------------------------------------------


@register(GROUP, quick=True)
def mach_refusal(St=2.0, resolution=10, G_factor=2.0) -> list[_Record]:
    """Body forces whose Poiseuille peak 1.5⟨v⟩ would exceed lattice Mach 0.1, refused before any
    step: (a) St = 2 at the paper's d/δx = 10 (Ma = 0.22; reason names St); (b) the same scene
    given by its pressure gradient G (G_factor × the G of St = 0.84 at d/δx = 10, which sits at
    Ma = 0.094; reason names G); (c) the Fluid itself given a target velocity above the bound
    (reason names u_target). Nothing is reduced: refusal costs no step."""
    from solver.lbm.fluid import Fluid
    g084 = Scene(St=0.84, resolution=resolution, h_d=2.0, l_d=10.0).derived["G_si"]
    return [
        _refusal("mach_St_refused", lambda: Scene(St=St, resolution=resolution, h_d=2.0, l_d=10.0), "St"),
        _refusal("mach_G_refused", lambda: Scene(G=G_factor * g084, St=None, resolution=resolution,
                                                 h_d=2.0, l_d=10.0), "G"),
        _refusal("mach_fluid_refused", lambda: Fluid((4, 4, 4), 1.0, body_force=(0, 0, 1e-3),
                                                     u_target=0.1), "u_target"),
    ]
