"""Figure 3 of the paper in the coupled solver: (a) no rebound of two spheres at St_B = 0.4, (b)
drag + lubrication F/F_St of two spheres approached at constant velocity, and the single-sphere
drag they are normalised by."""
from __future__ import annotations

import math
import time

import numpy as np

from solver.coupling.system import CoupledSystem
from solver.dem import choose_n_sub, make_state
from .. import stokes_pair as _sp
from ..dem import D, NU, RHO_F, RHO_RATIO, Record
from ..registry import register
from .common import (
    GROUP, TAU, _dtype, _gap_pair, _sub, binary_stokes, lubrication_force, scene_units,
    stokes_drag)


# ----------------------------------------------------------------------------------------------
# 1. Figure 3(a): no rebound at St_B = 0.4
# ----------------------------------------------------------------------------------------------


def figure3a_run(push_force, resolution=10, box_d=(10, 5, 5), sep0_d=3.0, zeta_off_d=0.02,
                 after_viscous_times=3.0, d=D, max_steps=None, stop_at_switch_off=False,
                 tau=TAU, collision="bgk", precision="f64", radius_offset_lu=0.0):
    """One pendulum-like run: spheres at x separation ``sep0_d``·d (centre to centre) in the box
    centre, constant force ``push_force`` (N, +x) on sphere 1 until the gap ζ ≤ ``zeta_off_d``·d
    ("just prior to contact"), then free; after first contact (ζ ≤ 0) run
    ``after_viscous_times`` · d²/ν more (or stop at the switch-off if ``stop_at_switch_off``).

    The contact velocities u_c1, u_c2 are taken at the switch-off step (the approach velocities
    just before contact): closer in, at gaps below a lattice spacing, the PSM spheres share nodes
    and the velocities at the last step with ζ > 0 mostly show the two spheres locked together by
    the shared nodes (both are in details). Returns a dict with u_c1, u_c2 (m s⁻¹), St_B, t_c,
    x_c, max gap after contact (m), trajectories. Torque not applied. ``tau``, ``collision``,
    ``precision`` select the LBM (δt = ν* δx²/ν follows τ, see :func:`scene_units`);
    ``radius_offset_lu`` the calibrated hydrodynamic radius (ΔR, δx; 0 = nominal)."""
    dtype = _dtype(precision)
    N = int(resolution)
    u = scene_units(d, N, tau=tau)
    shape = tuple(int(round(b * N)) for b in box_d)
    L = np.array(shape) * u.dx_si
    c = 0.5 * L
    r = d / 2
    st = make_state([[c[0] - 0.5 * sep0_d * d, c[1], c[2]], [c[0] + 0.5 * sep0_d * d, c[1], c[2]]],
                    r, RHO_RATIO * RHO_F)
    on = {"push": True}

    def extra(system):
        f = np.zeros((system.state.n, 3))
        if on["push"]:
            f[0, 0] = push_force
        return f

    u_est = push_force / stokes_drag(1.0, d)
    n_sub, reason = choose_n_sub(0.0, u.dt_si, d, max(u_est, 1e-6))
    cs = CoupledSystem.periodic_box(shape, u, st, tau=tau, collision=collision, n_sub=n_sub,
                                    dtype=dtype, extra_force=extra,
                                    radius_offset_lu=radius_offset_lu)
    t_visc = d * d / NU
    n_after = int(math.ceil(after_viscous_times * t_visc / u.dt_si))
    max_steps = max_steps or int(20 * sep0_d * d / max(u_est, 1e-9) / u.dt_si) + n_after
    ts, x1, x2, v1, v2, zs = [], [], [], [], [], []
    k_contact = None
    k_off = None
    for k in range(max_steps):
        s = cs.state
        z = _gap_pair(s)
        ts.append(cs.t_si); x1.append(s.position[0, 0]); x2.append(s.position[1, 0])
        v1.append(s.velocity[0, 0]); v2.append(s.velocity[1, 0]); zs.append(z)
        if on["push"] and z <= zeta_off_d * d:
            on["push"] = False
            k_off = k
            if stop_at_switch_off:
                break
        if k_contact is None and z <= 0.0:
            k_contact = k
        if k_contact is not None and k - k_contact >= n_after:
            break
        cs.step(1)
        if not np.all(np.isfinite(cs.state.position)):
            raise FloatingPointError("figure 3(a): non-finite particle state")
    if k_off is None:
        raise RuntimeError("figure 3(a): the gap never closed to the switch-off distance")
    du = v1[k_off] - v2[k_off]
    zs = np.array(zs)
    res = {"u_c1": v1[k_off], "u_c2": v2[k_off], "St_B": binary_stokes(du, d), "n_sub": n_sub,
           "n_sub_reason": reason, "steps": len(zs), "t": np.array(ts), "x1": np.array(x1),
           "x2": np.array(x2), "gap": zs, "v1": np.array(v1), "v2": np.array(v2), "k_off": k_off,
           "contact": k_contact is not None}
    if k_contact is not None:
        after = zs[k_contact:]
        kc = k_contact - 1
        res.update({"t_c": ts[k_contact], "x_c": 0.5 * (x1[k_contact] + x2[k_contact]),
                    "max_gap_after_m": float(after.max()), "min_gap_m": float(zs.min()),
                    "final_gap_m": float(zs[-1]), "steps_after": len(after) - 1,
                    "St_B_last_step_before_contact": binary_stokes(v1[kc] - v2[kc], d)})
    elif not stop_at_switch_off:
        raise RuntimeError("figure 3(a): the spheres did not touch within the step budget")
    return res


def figure3a_rebound(resolution=10, box_d=(10, 5, 5), st_b=0.4, sep0_d=3.0, zeta_off_d=0.02,
                     after_viscous_times=3.0, gap_tol_d=0.01, st_tol=0.1, max_calib=8,
                     d=D, tau=TAU, collision="bgk", precision="f64",
                     radius_offset_lu=0.0) -> Record:
    """Figure 3(a): no rebound at St_B = 0.4 (paper: d/δx = 10, 10d × 5d × 5d periodic box,
    initial x separation 3d).

    St_B = (1/9)(ρ_p/ρ_f)(u_c1 − u_c2)d/ν with the velocities at the switch-off of the push
    (ζ = ``zeta_off_d``·d, just prior to contact; see :func:`figure3a_run`). The push force is
    calibrated to St_B: runs that stop at the switch-off, starting from the Stokes-drag estimate,
    rescaled by St_B target/measured (St_B ∝ force in the Stokes regime) until within ``st_tol``
    (relative) of the target (at most ``max_calib`` of them; St_B grows faster than the force, as
    about F^1.6 here, so the rescaling overshoots and alternates, and with a calibrated radius it
    took 6 runs where 4 used to be the limit: the records then came from St_B 0.33–0.36, outside
    the target, and rebounded far less than at 0.4); then the full run continues
    ``after_viscous_times`` d²/ν after first contact. Passed when |St_B/0.4 − 1| ≤ ``st_tol`` and
    the gap after first contact never exceeds ``gap_tol_d``·d (0.01 d = 0.1 δx at d/δx = 10; a dry
    contact with e = 0.8 would separate at 0.8 (u_c1 − u_c2)). value = max gap after contact / d.
    Torque not applied. Fine case: d/δx = 10 (250 k nodes, a few thousand steps).
    ``tau``, ``collision``, ``precision``: the LBM of :func:`figure3a_run`."""
    t0 = time.perf_counter()
    lb = {"tau": tau, "collision": collision, "precision": precision,
          "radius_offset_lu": radius_offset_lu}
    du_target = 9.0 * st_b * NU / (RHO_RATIO * d)
    force = stokes_drag(du_target, d)
    runs = []
    for it in range(max_calib):
        res = figure3a_run(force, resolution, box_d, sep0_d, zeta_off_d, d=d, stop_at_switch_off=True,
                           **lb)
        runs.append({"force_N": force, "St_B": res["St_B"]})
        if abs(res["St_B"] / st_b - 1) <= st_tol:
            break
        force *= st_b / res["St_B"]
    res = figure3a_run(force, resolution, box_d, sep0_d, zeta_off_d,
                       after_viscous_times=after_viscous_times, d=d, **lb)
    runs.append({"force_N": force, "St_B": res["St_B"], "final": True})
    gap_after = res["max_gap_after_m"] / d
    ok_st = abs(res["St_B"] / st_b - 1) <= st_tol
    passed = bool(ok_st and gap_after <= gap_tol_d)
    t, tc = res["t"], res["t_c"]
    return Record(f"coupled_figure3a_rebound_N{resolution}", GROUP, gap_after, 0.0, gap_tol_d,
                  "max gap after contact / d (absolute)", passed,
                  {"St_B": res["St_B"], "St_B_target": st_b, "St_B_tol_rel": st_tol,
                   "St_B_last_step_before_contact": res["St_B_last_step_before_contact"],
                   "u_c1_m_s": res["u_c1"], "u_c2_m_s": res["u_c2"], "calibration": runs,
                   "min_gap_over_d": res["min_gap_m"] / d, "final_gap_over_d": res["final_gap_m"] / d,
                   "n_sub": res["n_sub"], "n_sub_reason": res["n_sub_reason"],
                   "resolution": resolution, "box_d": list(box_d), "sep0_d": sep0_d,
                   "zeta_off_d": zeta_off_d, "steps_after_contact": res["steps_after"], **lb,
                   "apply_torque": False, "dry_rebound_speed_m_s": 0.8 * (res["u_c1"] - res["u_c2"]),
                   "dry_rebound_distance_over_d": 0.8 * (res["u_c1"] - res["u_c2"]) * (t[-1] - tc) / d,
                   "t_minus_tc_s": _sub(t - tc), "x1_minus_xc_over_d": _sub((res["x1"] - res["x_c"]) / d),
                   "x2_minus_xc_over_d": _sub((res["x2"] - res["x_c"]) / d),
                   "wall_s": time.perf_counter() - t0})


@register(GROUP, quick=True)
def figure3a_quick() -> Record:
    """Coarse figure 3(a): d/δx = 6 in a 6d × 3d × 3d box (spheres 2d apart), 2 viscous times
    after contact; same criteria as the fine case. At this resolution the gap reopens by
    ≈ 0.015 d (0.09 δx) and stays there, so the record fails the 0.01 d criterion; the fluid still
    removes ≈ 99 % of the dry (e = 0.8) rebound distance (details)."""
    return figure3a_rebound(resolution=6, box_d=(6, 3, 3), sep0_d=2.0, after_viscous_times=2.0)


@register(GROUP, quick=False)
def figure3a_fine() -> Record:
    """Figure 3(a) at the paper's d/δx = 10, 10d × 5d × 5d."""
    return figure3a_rebound()


# ----------------------------------------------------------------------------------------------
# 2. Figure 3(b): drag + lubrication of two approaching spheres
# ----------------------------------------------------------------------------------------------


def single_sphere_drag(u_si, resolution=10, box_d=(10, 5, 5), d=D, steady_viscous_times=4.0,
                       tau=TAU, collision="bgk", precision="f64", method="linear",
                       radius_offset_lu=0.0):
    """Drag (N, magnitude) on one sphere moving at constant ``u_si`` (+x) through the same periodic
    box, the fluid's net momentum held at zero by a uniform body force equal to the particle's
    momentum input (−F_h/Σ(1 − B) per node, so the box is a periodic array of spheres moving
    through fluid at rest on average, the frame of the symmetric pair). Averaged over the last
    node crossing (1/u_lu steps) after ``steady_viscous_times`` d²/ν. Returns (F, history).
    ``tau``, ``collision``, ``precision`` select the LBM (δt follows τ); ``method`` the solid
    fraction map ("linear" production ε or "exact" sub-sampling); ``radius_offset_lu`` the
    calibrated hydrodynamic radius (ΔR, δx; 0 = nominal)."""
    dtype = _dtype(precision)
    N = int(resolution)
    u = scene_units(d, N, tau=tau)
    shape = tuple(int(round(b * N)) for b in box_d)
    L = np.array(shape) * u.dx_si
    st = make_state([0.5 * L], d / 2, RHO_RATIO * RHO_F, velocity=[[u_si, 0, 0]], fixed=[1])
    cs = CoupledSystem.periodic_box(shape, u, st, tau=tau, collision=collision, dtype=dtype,
                                    method=method, radius_offset_lu=radius_offset_lu)
    u_lu = u_si * u.dt_si / u.dx_si
    n_cross = int(math.ceil(1.0 / u_lu))
    n_steady = int(math.ceil(steady_viscous_times * d * d / NU / u.dt_si))
    F = []
    for k in range(n_steady + n_cross):
        cs.step(1)
        fx = cs.hydro_force_si[0, 0]
        F.append(fx)
        # momentum balance: the fluid received −F_h; give it +F_h back uniformly
        w = float(np.sum(1.0 - cs.psm_weight()))
        cs.fluid.body_force = np.array([fx / u.force_scale / w, 0.0, 0.0])
    F = np.array(F)
    return float(-F[-n_cross:].mean()), F


def _best_eta_e(zetas_d, f_over_fst, fst_unbounded_over_box):
    """η_e/d minimising the worst relative error of F/F_St against 1 + s·(d/4)/(ζ + η_e) over the
    sampled ζ/d, for s = F_St,unbounded/F_St,box (reading 1, the records) and s = 1 (lubrication
    relative to the unbounded Stokes drag). Returns {reading: {eta_e_over_d, worst_rel_error}}."""
    from scipy.optimize import minimize_scalar

    out = {}
    for name, s in (("box_F_St", fst_unbounded_over_box), ("unbounded_ratio", 1.0)):
        def worst(eta, s=s):
            return float(np.max(np.abs(f_over_fst / (1.0 + s * 0.25 / (zetas_d + eta)) - 1.0)))
        r = minimize_scalar(worst, bounds=(1e-4, 0.3), method="bounded", options={"xatol": 1e-5})
        out[name] = {"eta_e_over_d": float(r.x), "worst_rel_error": float(r.fun)}
    return out


def figure3b_lubrication(resolution=10, box_d=(10, 5, 5), re_p=0.2, zeta0_d=2.0, eta_e_d=0.034,
                         zetas_d=(0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0), tol=0.10, d=D,
                         zeta_stop_d=0.005, tau=TAU, collision="bgk", precision="f64",
                         method="linear", exact_tol=0.10, exact_check_from_d=0.5,
                         radius_offset_lu=0.0) -> list[Record]:
    """Figure 3(b): total hydrodynamic force on two spheres approached at constant velocity.

    Set-up: both spheres prescribed (DEM ``fixed``) at ±u along x, u = ``re_p`` ν/d (particle
    Reynolds number u d/ν), relative velocity ū = 2u, started ``zeta0_d``·d apart at the box centre
    from fluid at rest. F = mean of the two spheres' |F_x| (equal by symmetry), recorded every
    LBM step against the gap ζ the map saw. F_St = the drag on one sphere moving at the same u in
    the same box (:func:`single_sphere_drag`, measured; a periodic array with zero mean flow).

    The paper (§2.3) says only that two smooth spheres are "approached at constant velocity" and
    the total force on each is measured, normalised by "the Stokes drag force F_St", with ū in
    (2.11) "the relative velocity"; it gives neither the box, nor whether one or both spheres move,
    nor whether F_St is 3πρνdu or a measured drag. Here both move (ū = 2u, the symmetric case).

    Records, two references:

    1. The reference (the check): exact Stokes flow for smooth spheres of the physical radius in
       the same box: Maude (1961) / Brenner (1961) pair resistance λ with the periodic images at
       point-force order (Hasimoto 1959), F/F_St =
       :func:`~solver.verification.stokes_pair.pair_force_in_box` /
       :func:`~solver.verification.stokes_pair.periodic_drag_factor` (both F normalised by box
       drag, so the PSM's own drag error largely cancels). Records ``..._exact_zeta…`` for the
       ζ/d of ``zetas_d`` with ζ ≥ (2/3)δx, where the paper (§2.3) says the LBM gets the total
       force right; tolerance relative ``exact_tol`` = 10 %, checked for ζ/d ≥
       ``exact_check_from_d`` (0.5 for the nominal method, 0.1 with the calibrated hydrodynamic
       radius); below it they are report-only with the method error as their note.
    2. The paper's own comparison, kept as report-only records ("not reproduced"):
       F_ref/F_St = 1 + F_lub/F_St with (2.11), ū = 2u, η_e = ``eta_e_d``·d, F_lub divided by the
       same measured box F_St. One Record per ζ/d in ``zetas_d`` (value F/F_St, interpolated
       linearly in ζ; the 10 % ``tol`` is stated, not checked), plus the summary Record (last;
       worst relative error, the tables of both references in details). (2.11) is only the
       leading lubrication term (below), so no lattice result is expected to match it.
    ``radius_offset_lu``: the calibrated hydrodynamic radius ΔR (δx) for both runs (0 = nominal).

    Findings (measured with this function's set-up, 10d × 5d × 5d, Re_p = 0.2, BGK):

    - (2.11) is only the leading lubrication term: the exact smooth-sphere λ is 22–28 % above
      Stokes + (2.11) with η_e = 0 over ζ/d = 0.1–1 (λ = a/2h + (9/20) ln(a/h) + 1.35 + … near
      contact, 1 + 3a/2ℓ far away; Stokes + (2.11) omits the log, the constant and the far-field
      interaction). That reference is an approximation, not an exact value.
    - The periodic box raises one sphere's drag by 1.413 (point-force theory for the mapped
      radius; measured 1.333 at d/δx = 10), the symmetric pair (net force 0, no backflow) only by
      6–10 % at ζ/d = 0.1–1.5. Dividing F_lub by the box F_St (reading 1, the records) lowers the
      reference's lubrication part by 1.33; the other reading, 1 + (d/4)/(ζ + η_e) (lubrication
      relative to the unbounded Stokes drag), is in details as ``reference_unbounded_ratio``.
      Neither matches within 10 % over ζ/d = 0.01–1 with η_e/d = 0.034. Reading 1 at
      d/δx = 10: −18 % (0.01), −10 % (0.02), +11 % (0.1), +14 % (0.2); no η_e brings it within
      10 % (best η_e/d = 0.037, worst error 14 %: the shape differs). The other reading: −36 %
      (0.01), within 7 % for ζ/d ≥ 0.1; its best fit η_e/d = 0.061 (worst 5 %).
    - Resolution (τ = 1): F/F_St at ζ/d = 0.01 is 3.60, 4.31, 4.83 at d/δx = 8, 10, 12 (vs
      reading 1: −33 %, −18 %, −7 %; at 0.2: +9 %, +14 %, +18 %). The best-fit η_e scales with δx,
      not d: 0.079, 0.061, 0.050 d (≈ 0.6 δx) in the other reading, 0.052, 0.037, 0.029 d in
      reading 1. So η_e/d = 0.034 is a property of d/δx = 10, as the paper says.
    - Against exact Stokes flow in the box (mapped radius) the deficit shrinks with resolution:
      at ζ/d = 0.1: −29, −24, −19 %; 0.2: −15, −12, −10 %; 0.5: −6, −4 to −5, −4 %; 1.0: −1 %
      (d/δx 8, 10, 12; 10 from a start 2d or 1d apart).
      The PSM sphere's hydrodynamic radius is smaller than the mapped one; read off the
      single-sphere box drag (:func:`~solver.verification.stokes_pair.hydrodynamic_radius`) it is
      a − 0.24, 0.21, 0.19 δx (d/δx 8, 10, 12; README: ≈ 0.19 δx from Zick & Homsy), so the
      hydrodynamic gap is ζ + 0.4–0.5 δx. With that radius and gap the exact theory matches within
      4.3 % for ζ/d ≥ 0.1 at every resolution (details ``exact_hydrodynamic_radius``); the deficit
      left, −8 to −9 % at ζ/d = 0.05 and −18 to −27 % at 0.01, is the unresolved gap (< ½ δx):
      the nodes the two spheres share carry the ε-weighted mean of ±u (≈ 0), and the squeeze
      flow through them is not represented.
    - Not a bug: the two spheres' forces are equal and opposite to 4e-14 (split by ε share), the
      exact sub-sampled ε changes F/F_St by ≤ 1.1 % (d/δx = 8), starting 1d instead of 2d apart
      changes it by < 0.5 % at ζ/d ≤ 0.3. τ matters: at d/δx = 8, τ = 0.8 gives a smaller radius
      deficit (0.15 δx) and F/F_St 3.97 instead of 3.60 at ζ/d = 0.01 (+10 %).

    Torque not applied. ``tau``, ``collision``, ``precision``, ``method`` select the LBM and the
    solid-fraction map (δt follows τ) for both the pair and the single-sphere F_St run.
    Fine case: d/δx = 10 in 10d × 5d × 5d."""
    t0 = time.perf_counter()
    lb = {"tau": tau, "collision": collision, "precision": precision, "method": method,
          "radius_offset_lu": radius_offset_lu}
    dtype = _dtype(precision)
    N = int(resolution)
    u = scene_units(d, N, tau=tau)
    u_si = re_p * NU / d
    F_st, _ = single_sphere_drag(u_si, N, box_d, d, **lb)
    shape = tuple(int(round(b * N)) for b in box_d)
    L = np.array(shape) * u.dx_si
    c = 0.5 * L
    sep = d + zeta0_d * d
    st = make_state([[c[0] - sep / 2, c[1], c[2]], [c[0] + sep / 2, c[1], c[2]]], d / 2,
                    RHO_RATIO * RHO_F, velocity=[[u_si, 0, 0], [-u_si, 0, 0]], fixed=[1, 1])
    cs = CoupledSystem.periodic_box(shape, u, st, tau=tau, collision=collision, dtype=dtype,
                                    method=method, radius_offset_lu=radius_offset_lu)
    Z, F = [], []
    while True:
        z = _gap_pair(cs.state)
        if z < zeta_stop_d * d:
            break
        cs.step(1)
        f = cs.hydro_force_si
        Z.append(z)
        F.append(0.5 * (-f[0, 0] + f[1, 0]))
    Z = np.array(Z)[::-1]
    F = np.array(F)[::-1]
    u_rel = 2.0 * u_si
    f0 = stokes_drag(u_si, d)
    # exact theory, lengths in units of d
    box = tuple(float(s) / N for s in shape)
    a = 0.5
    kb = _sp.periodic_drag_factor(a, box)
    a_h = _sp.hydrodynamic_radius(F_st / f0, a, box)
    tag = ("_calibrated" if radius_offset_lu else "") + ("_tclb" if method == "tclb" else "")
    kb_h = _sp.periodic_drag_factor(a_h, box)
    gap_shift = 2.0 * (a - a_h)
    out, exact_out = [], []
    errs, exact_errs = [], []
    rows, exact_rows = [], []
    for zd in zetas_d:
        f = float(np.interp(zd * d, Z, F))
        val = f / F_st
        ref = 1.0 + float(lubrication_force(u_rel, zd * d, d, eta_e_d * d)) / F_st
        err = val / ref - 1.0
        errs.append(err)
        ref_unb = 1.0 + float(lubrication_force(u_rel, zd * d, d, eta_e_d * d)) / f0
        lam = _sp.two_sphere_approach_lambda(zd / a)
        smooth = 1.0 + float(lubrication_force(u_rel, zd * d, d, 0.0)) / f0
        ex = _sp.pair_force_in_box(zd, a, box) / kb
        ex_h = _sp.pair_force_in_box(zd + gap_shift, a_h, box) / kb_h
        rows.append({"zeta_d": zd, "F_over_FSt": val, "reference": ref, "rel_error": err,
                     "reference_unbounded_ratio": ref_unb, "rel_error_unbounded_ratio": val / ref_unb - 1.0})
        exact_rows.append({"zeta_d": zd, "F_over_FSt": val, "exact_in_box": ex,
                           "rel_error": val / ex - 1.0, "exact_unbounded_lambda": lam,
                           "stokes_plus_2_11_smooth": smooth,
                           "stokes_plus_2_11_smooth_vs_lambda": smooth / lam - 1.0,
                           "exact_hydrodynamic_radius": ex_h, "rel_error_hydrodynamic": val / ex_h - 1.0})
        out.append(Record(f"coupled_figure3b_N{N}{tag}_zeta{zd:g}d", GROUP, val, ref, tol,
                          "F/F_St vs Stokes + (2.11) (rel.)", abs(err) <= tol,
                          {"zeta_over_d": zd, "rel_error": err}, report_only=True,
                          note=f"not reproduced: {100 * err:+.1f} % vs Stokes + (2.11), η_e/d = "
                               f"{eta_e_d:g}; (2.11) is only the leading lubrication term"))
        if zd * N >= 2.0 / 3.0:
            e = val / ex - 1.0
            exact_errs.append(e)
            checked = zd >= exact_check_from_d - 1e-12
            exact_out.append(Record(f"coupled_figure3b_N{N}{tag}_exact_zeta{zd:g}d", GROUP, val, ex,
                                    exact_tol, "F/F_St vs exact Stokes pair in the box (rel. tol)",
                                    abs(e) <= exact_tol,
                                    {"zeta_over_d": zd, "rel_error": e, "exact_unbounded_lambda": lam,
                                     "box_pair_factor": _sp.pair_force_in_box(zd, a, box) / lam,
                                     "box_single_factor": kb, "checked_from_zeta_over_d": exact_check_from_d},
                                    report_only=not checked,
                                    note="" if checked else f"method error {100 * e:+.1f} % (not checked "
                                    f"below ζ/d {exact_check_from_d:g})"))
    worst = max(errs, key=abs)
    out.extend(exact_out)
    fits = _best_eta_e(np.array(zetas_d), np.array([r["F_over_FSt"] for r in rows]), f0 / F_st)
    by_zeta = ", ".join(f"{100 * e:+.0f} % at {zd:g}" for zd, e in zip(zetas_d, errs))
    out.append(Record(f"coupled_figure3b_N{N}{tag}_worst", GROUP, worst, 0.0, tol,
                      "relative error of F/F_St vs Stokes + (2.11)", all(abs(e) <= tol for e in errs),
                      {"table": rows, "exact_table": exact_rows,
                       "exact_worst_rel_error": max(exact_errs, key=abs) if exact_errs else None,
                       "eta_e_best_fit": fits,
                       "F_St_N": F_st, "F_St_unbounded_N": f0,
                       "F_St_over_unbounded": F_st / f0, "box_single_factor_theory": kb,
                       "hydrodynamic_radius_over_d": a_h,
                       "radius_deficit_over_dx": (a - a_h) * N, "u_m_s": u_si, "Re_p": re_p,
                       "eta_e_over_d": eta_e_d, "resolution": N, "box_d": list(box_d),
                       "zeta0_over_d": zeta0_d, "apply_torque": False, **lb,
                       "curve_zeta_over_d": _sub(Z / d), "curve_F_over_FSt": _sub(F / F_st),
                       "wall_s": time.perf_counter() - t0},
                      report_only=True,
                      note=f"not reproduced (Stokes + (2.11), η_e/d {eta_e_d:g}): {by_zeta} (ζ/d); "
                           "(2.11) is only the leading lubrication term, 22–28 % below the exact "
                           "pair force at ζ/d 0.1–1"))
    return out


@register(GROUP, quick=True)
def figure3b_quick() -> list[Record]:
    """Coarse figure 3(b): d/δx = 6 in a 6d × 3d × 3d box, start 1d apart, Re_p = 0.4; same
    reference and tolerance as the fine case (a coarse lattice resolves less of the gap)."""
    return figure3b_lubrication(resolution=6, box_d=(6, 3, 3), re_p=0.4, zeta0_d=1.0,
                                zetas_d=(0.01, 0.05, 0.1, 0.2, 0.5))


@register(GROUP, quick=False)
def figure3b_fine() -> list[Record]:
    """Figure 3(b) at d/δx = 10, 10d × 5d × 5d, ζ/d from 0.01 to 1."""
    return figure3b_lubrication()


@register(GROUP, quick=False)
def figure3b_fine_tclb() -> list[Record]:
    """Figure 3(b) at d/δx = 10 with the paper's own code's PSM sharing rule (``method="tclb"``,
    docs/design.md §8.12), report-only where the nominal case is. Measured 2026-12-24: F/F_St
    4.54 at ζ/d 0.01 (this solver's rule: 4.31). The best-fit η_e/d against Stokes + (2.11),
    reading 1, is 0.0337, the paper's 0.034, with ours 0.037. Both fits leave a worst error of
    14 %, so the fit tells the two rules apart only weakly."""
    return figure3b_lubrication(method="tclb")
