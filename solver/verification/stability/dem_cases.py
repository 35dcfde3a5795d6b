"""Stability cases 6–7, contacts at the edges of the domain: a pair contact across the periodic y
boundary, and a contact at the moment one of its particles is removed at the outlet."""
from __future__ import annotations

import math
import time

import numpy as np

from solver.coupling.system import CoupledSystem
from solver.coupling.units import LatticeUnits
from solver.dem import DEMParams, Material, make_state
from solver.dem.substep import choose_n_sub
from solver.dem.sphere import sphere_mass
from solver.trial.derive import lattice_time_step
from ..registry import Record as _Record, register
from .monitor import GROUP, OVERLAP_MAX_D, Record


# ---------------------------------------------------------------------------------------------
# 6. contact across the periodic y boundary
# ---------------------------------------------------------------------------------------------


def _two_sphere_box(y0, dy_nodes, shape, resolution, d, v_app, hamaker_pair, n_sub, steps):
    """Two spheres approaching each other along y at ±v_app, centres at y0 and y0 + 2R + gap
    (wrapped into [0, h)), in a periodic fluid box at rest; returns the trajectory (y relative
    separation, minimum image) and the diagnostics."""
    dx = d / resolution
    units = LatticeUnits(dx, lattice_time_step(d, resolution, 1e-6, 1.0), 1000.0)
    nx, ny, nz = shape
    h = ny * dx
    R = d / 2
    mat = Material()
    gap = 0.05 * d
    ya = (y0 + dy_nodes * dx) % h
    yb = (ya + 2 * R + gap) % h
    pos = np.array([[0.5 * nx * dx, ya, 0.5 * nz * dx], [0.5 * nx * dx, yb, 0.5 * nz * dx]])
    vel = np.array([[0.0, v_app, 0.0], [0.0, -v_app, 0.0]])
    st = make_state(pos, R, 3.5 * 1000.0, velocity=vel)
    # a constant push together (the Stokes drag at v_app) keeps them pressed into contact
    f_push = 3.0 * math.pi * 1000.0 * 1e-6 * d * v_app
    push = np.array([[0.0, f_push, 0.0], [0.0, -f_push, 0.0]])
    sysm = CoupledSystem.periodic_box(shape, units, st, params=DEMParams(mat, 0.0, hamaker_pair),
                                      n_sub=n_sub, extra_force=lambda _s: push)
    m0 = sysm.fluid.total_mass()
    sep, ov_max, p_y = [], 0.0, []
    for _ in range(steps):
        sysm.step(1)
        s = sysm.state
        dyv = s.position[1, 1] - s.position[0, 1]
        dyv -= h * np.round(dyv / h)
        sep.append(dyv)
        ov_max = max(ov_max, (2 * R - abs(dyv)) / d)
        p_y.append(float((s.mass * s.velocity[:, 1]).sum()))
    s = sysm.state
    return {"sep": np.array(sep), "overlap_max_d": ov_max,
            "mass_drift": abs(sysm.fluid.total_mass() / m0 - 1.0),
            "finite": bool(np.all(np.isfinite(s.position)) and np.all(np.isfinite(s.velocity))),
            "v_after": s.velocity[:, 1].tolist(), "ya": ya, "yb": yb, "p_y": np.array(p_y),
            "h": h, "dt": units.dt_si}


@register(GROUP, quick=True)
def periodic_y_contact(resolution=5, shape=(15, 15, 15), v_app=0.02, A131=10e-21, steps=400,
                       d=5e-6) -> _Record:
    """Two spheres colliding head-on in y across the periodic y boundary (y = 0 ≡ h) in a periodic
    fluid box at rest — started 0.05 d apart at ±v_app and pressed together by a constant force
    equal to the Stokes drag at v_app, so they meet and stay in contact — with the DLVO pair
    attraction on (A131 = 10e-21 J), against the same collision in
    the middle of the box (shifted by an integer number of nodes, so the discrete system is the
    same up to the translation). Pass: the separations of the two runs agree to 1e-9 d at every
    step (the periodic image finds the contact), overlap < 5 % d, contact happened (separation
    fell below 2R), no NaN, fluid mass drift ≤ 1e-6.

    Reduced: d/δx = 5, box 3 d, ``steps`` = 400 LBM steps, v_app = 0.02 m/s (St-scale 0.04); full:
    the same collision inside the paper cell at d/δx = 10."""
    dx = d / resolution
    mat = Material()
    v = 2 * v_app
    tc = min(1e9, 2.868 * ((0.25 * sphere_mass(3.5e3, d / 2)) ** 2 / (0.25 * d * mat.y_eff ** 2 * v)) ** 0.2)
    dt = lattice_time_step(d, resolution, 1e-6, 1.0)
    n_sub, reason = choose_n_sub(0.0, dt, d, v, hamaker_pair=A131, material=mat)
    t0 = time.perf_counter()
    ny = shape[1]
    # wrapped: sphere A just below y = h, B across the boundary near y = 0
    wrap = _two_sphere_box((ny - 5) * dx, 0, shape, resolution, d, v_app, A131, n_sub, steps)
    mid = _two_sphere_box((ny - 5) * dx, -(ny // 2), shape, resolution, d, v_app, A131, n_sub, steps)
    wall = time.perf_counter() - t0
    diff = float(np.max(np.abs(wrap["sep"] - mid["sep"]))) / d
    crossed = (wrap["ya"] + 0.5 * d + 0.1 * d) > wrap["h"] - 1e-15 or wrap["yb"] < wrap["ya"]
    touched = bool(np.min(wrap["sep"]) < d)
    ok = (diff <= 1e-9 and wrap["overlap_max_d"] < OVERLAP_MAX_D and touched and wrap["finite"]
          and wrap["mass_drift"] <= 1e-6 and bool(crossed))
    return Record("periodic_y_contact", diff, 0.0, 1e-9, "max |Δ separation| wrapped vs interior / d",
                  ok, {"n_sub": n_sub, "n_sub_reason": reason, "overlap_max_d": wrap["overlap_max_d"],
                       "min_separation_d": float(np.min(wrap["sep"])) / d, "contacted": touched,
                       "across_boundary": bool(crossed), "y_a_over_h": wrap["ya"] / wrap["h"],
                       "y_b_over_h": wrap["yb"] / wrap["h"], "mass_drift": wrap["mass_drift"],
                       "v_after_wrapped": wrap["v_after"], "v_after_interior": mid["v_after"],
                       "momentum_y_drift": float(np.ptp(wrap["p_y"])),
                       "hertz_contact_time_s": tc, "dt_lbm_s": dt, "wall_s": wall,
                       "reduced": f"d/δx={resolution}, box {shape}, {steps} steps"})


# ---------------------------------------------------------------------------------------------
# 7. a contact at the moment of outlet removal
# ---------------------------------------------------------------------------------------------


@register(GROUP, quick=True)
def outlet_contact(resolution=5, shape=(15, 15, 20), v=0.02, overlap_d=0.004, A131=10e-21,
                   steps_after=200, d=5e-6) -> _Record:
    """Two spheres in contact (overlap ``overlap_d`` d, pair DLVO on) moving together in +z, the
    leading one a nanometre before the outlet z = l, in a periodic fluid box: the leader is
    removed in the first LBM step while its contact (and tangential-history slot) is live.
    Pass: right after the removal the follower feels no DEM force from the removed particle
    (its interaction force is exactly 0: no wall or other particle in reach) and holds no history
    slot naming it; after :meth:`CoupledSystem.compact` and ``steps_after`` further steps the
    state is finite, no overlap, the fluid mass drift ≤ 1e-6 and the follower's speed stays
    below 2 v (no kick).

    Reduced: d/δx = 5, box 3 × 3 × 4 d; full: the same event at the paper cell's outlet."""
    from solver.dem.state import EMPTY
    dx = d / resolution
    units = LatticeUnits(dx, lattice_time_step(d, resolution, 1e-6, 1.0), 1000.0)
    nx, ny, nz = shape
    l = nz * dx
    R = d / 2
    mat = Material()
    n_sub, reason = choose_n_sub(0.0, units.dt_si, d, v, hamaker_pair=A131, material=mat)
    zA = l - 1e-9
    zB = zA - (2 * R - overlap_d * d)
    pos = np.array([[0.5 * nx * dx, 0.5 * ny * dx, zA], [0.5 * nx * dx, 0.5 * ny * dx, zB]])
    st = make_state(pos, R, 3.5e3, velocity=[[0, 0, v], [0, 0, v]])
    t0 = time.perf_counter()
    sysm = CoupledSystem.periodic_box(shape, units, st, params=DEMParams(mat, 0.0, A131), n_sub=n_sub)
    m0 = sysm.fluid.total_mass()
    sysm.dem._ensure_forces()
    f_contact0 = float(sysm.state.force[1, 2])
    hist_before = int(np.sum(sysm.state.hist_partner[0] == 1))
    removed = sysm.step(1)
    s = sysm.state
    f_after = float(np.abs(s.force[1]).max())
    hist_left = int(np.sum(s.hist_partner[0] == 1)) + int(np.sum(s.hist_partner[1] == 0))
    n_drop = sysm.compact()
    vmax = 0.0
    for _ in range(steps_after):
        sysm.step(1)
        vmax = max(vmax, float(np.abs(sysm.state.velocity).max()))
    s = sysm.state
    finite = bool(np.all(np.isfinite(s.position)) and np.all(np.isfinite(s.velocity)))
    drift = abs(sysm.fluid.total_mass() / m0 - 1.0)
    wall = time.perf_counter() - t0
    ok = (list(removed) == [0] and f_after == 0.0 and hist_left == 0 and n_drop == 1 and s.n == 1
          and finite and drift <= 1e-6 and vmax < 2 * v and f_contact0 < 0.0)
    return Record("outlet_contact", f_after, 0.0, 0.0, "N (follower's DEM force after removal)", ok,
                  {"n_sub": n_sub, "n_sub_reason": reason, "removed": [int(i) for i in removed],
                   "contact_force_before_N": f_contact0, "history_slots_before": hist_before,
                   "history_slots_left": hist_left, "follower_speed_max_over_v": vmax / v,
                   "mass_drift": drift, "finite": finite, "overlap_max_d": overlap_d,
                   "wall_s": wall, "reduced": f"d/δx={resolution}, box {shape}"})
