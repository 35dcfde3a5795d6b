"""Verification cases of the coupled LBM–DEM solver (paper §2.3 figures 3, 4, 5 and §3.4
figure 11).

Every case runs the real :class:`solver.coupling.system.CoupledSystem` (PSM fluid + DEM + Coupler);
nothing is replaced by a drag law. The physical scene is the paper's (docs/design.md §3): water
(ρ_f = 1000 kg m⁻³, ν = 1e-6 m² s⁻¹), ρ_p/ρ_f = 3.5, d = 5 µm, ν* = 1/6 (τ = 1, BGK), so
δx = d/N and δt = ν* δx²/ν (N = d/δx, the "resolution"). SI units unless a name ends in ``_lu``.

Hydrodynamic torque: computed by the coupler in every case but **not applied** (paper §2.2,
``apply_torque=False``) unless a case says otherwise; none of the cases here applies it.

Cases (group "coupled"):

1. :func:`figure3a_rebound` — two spheres in a periodic 10d × 5d × 5d box, sphere 1 pushed by a
   constant force switched off just before contact, binary Stokes number St_B = 0.4: the gap must
   not reopen after contact.
2. :func:`figure3b_lubrication` — two spheres approached at constant velocity: F/F_St vs ζ/d
   against Stokes drag + lubrication (2.11) with η_e/d = 0.034, 10 %.
3. :func:`figure4_in_fluid` — figure 4 in a 5d periodic box: equilibrium ζ = 0.66σ ± 0.01σ.
4. :func:`figure5_in_fluid` — figure 5 with a flat channel wall: trapped/escaped against n_sub.
5. :func:`figure11_attachment` — §3.4 critical mean velocity ⟨v⟩* of a particle held on a ridge
   by the wall DLVO force (reduced test-cell section, bisection over the driving gradient).

Quick (``quick=True``) entries are coarse versions that run in seconds; the paper-resolution
versions are registered with ``quick=False``. Each case decides ``passed`` itself against the
tolerance stated in its docstring, and reports its numbers in ``details``.
"""
from __future__ import annotations

import math
import time

import numpy as np

from solver import dlvo
from solver.coupling.system import CoupledSystem
from solver.coupling.units import LatticeUnits
from solver.errors import ParameterError
from solver.dem import DEM, DEMParams, Geometry, Material, make_state, choose_n_sub
from solver.lbm.fluid import Fluid
from solver.lbm.geometry import flat_channel, test_cell
from solver.trial.derive import lattice_time_step, mean_velocity_from_gradient, pressure_gradient
from . import dem as _dem
from . import stokes_pair as _sp
from .dem import Record, D, RHO_F, NU, RHO_RATIO, SIGMA
from .registry import register

GROUP = "coupled"
TAU = 1.0  # ν* = 1/6 (paper §2.2)


# ----------------------------------------------------------------------------------------------
# Formulas (each cites its equation; SI units)
# ----------------------------------------------------------------------------------------------
def scene_units(d=D, resolution=10, nu=NU, rho_f=RHO_F, tau=TAU) -> LatticeUnits:
    """Lattice units of the paper scene: δx = d/N (m), δt = ν* δx²/ν (s), ρ_f (kg m⁻³) (docs/design.md §3)."""
    return LatticeUnits(d / resolution, lattice_time_step(d, resolution, nu, tau), rho_f)


def binary_stokes(du, d=D, nu=NU, density_ratio=RHO_RATIO):
    """Binary Stokes number St_B = (1/9)(ρ_p/ρ_f)(u_c1 − u_c2) d/ν (§2.3, figure 3a); du in m s⁻¹."""
    return density_ratio * du * d / (9.0 * nu)


def stokes_drag(u, d=D, rho_f=RHO_F, nu=NU):
    """Stokes drag magnitude F_St = 3π ρ_f ν d u (N) of an isolated sphere (u in m s⁻¹)."""
    return 3.0 * math.pi * rho_f * nu * d * u


def lubrication_force(u_rel, zeta, d=D, eta_e=0.034 * D, rho_f=RHO_F, nu=NU):
    """Normal lubrication force magnitude (2.11): 6π ρ_f ν ū (d/4)² / (ζ + η_e) (N); ū the
    relative (approach) velocity (m s⁻¹), ζ the gap (m), η_e the effective roughness (m)."""
    return 6.0 * math.pi * rho_f * nu * u_rel * (d / 4.0) ** 2 / (np.asarray(zeta) + eta_e)


def v0_from_adhesion(ad_w, hamaker=8.4e-21, d=D, rho_f=RHO_F, nu=NU):
    """V_0 = F_a,p-w / (Ad_w 3π ρ_f ν d) (m s⁻¹): (2.6) with V_0 in place of ⟨v⟩ (figure 5)."""
    return dlvo.max_adhesion_force("wall", hamaker, d) / (ad_w * 3.0 * math.pi * rho_f * nu * d)


def asperity_lever_ratio(a_over_d=0.1):
    """Figure 7 torque balance about the ridge corner of a sphere on the plane touching a ridge of
    height a: F_drag (R − a) = F_a √(2Ra − a²), so F_drag/F_a = √(2Ra − a²)/(R − a)
    (dimensionless; drag taken at the centre, adhesion normal to the plane through the centre)."""
    R = 0.5
    a = a_over_d
    return math.sqrt(2 * R * a - a * a) / (R - a)


def wall_shear_drag_coeff(w_over_d, d=D, rho_f=RHO_F, nu=NU):
    """Estimate of F_drag/⟨v⟩ (kg s⁻¹) for a sphere touching one wall of a planar Poiseuille
    channel: 1.7005 · 3πρνd · u(R) / ⟨v⟩ with u(x) = 6⟨v⟩ (x/w)(1 − x/w) at x = R (Goldman, Cox &
    Brenner 1967 shear-flow factor 1.7005 at contact; §2.1 ⟨v⟩ = G w²/(12ρν)). Used only to
    centre the bisection bracket of figure 11."""
    xw = 0.5 / w_over_d
    return 1.7005 * 3.0 * math.pi * rho_f * nu * d * 6.0 * xw * (1.0 - xw)


PRECISIONS = {"f64": np.float64, "f32": np.float32}


def _dtype(precision):
    """Population dtype of ``precision`` ('f64' or 'f32'); one-line error naming the field."""
    if precision not in PRECISIONS:
        raise ParameterError("precision", f"must be 'f64' or 'f32', got {precision!r}")
    return PRECISIONS[precision]


def _gap_pair(s, i=0, j=1):
    """Surface gap ζ (m) along x of spheres i < j (x_j > x_i)."""
    return s.position[j, 0] - s.position[i, 0] - s.radius[i] - s.radius[j]


def _sub(a, n=400):
    """At most n evenly spaced samples of a 1-D array (for details / plots)."""
    a = np.asarray(a)
    if a.size <= n:
        return a.tolist()
    return a[np.linspace(0, a.size - 1, n).astype(int)].tolist()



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
                     after_viscous_times=3.0, gap_tol_d=0.01, st_tol=0.1, max_calib=4,
                     d=D, tau=TAU, collision="bgk", precision="f64",
                     radius_offset_lu=0.0) -> Record:
    """Figure 3(a): no rebound at St_B = 0.4 (paper: d/δx = 10, 10d × 5d × 5d periodic box,
    initial x separation 3d).

    St_B = (1/9)(ρ_p/ρ_f)(u_c1 − u_c2)d/ν with the velocities at the switch-off of the push
    (ζ = ``zeta_off_d``·d, just prior to contact; see :func:`figure3a_run`). The push force is
    calibrated to St_B: runs that stop at the switch-off, starting from the Stokes-drag estimate,
    rescaled by St_B target/measured (St_B ∝ force in the Stokes regime) until within ``st_tol``
    (relative) of the target (at most ``max_calib`` of them); then the full run continues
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
    tag = "_calibrated" if radius_offset_lu else ""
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


# ----------------------------------------------------------------------------------------------
# 3. Figure 4 in fluid
# ----------------------------------------------------------------------------------------------
def figure4_in_fluid(resolution=10, box_d=5, hamaker=2e-21, ratio=1.22, zeta0_sigma=0.62,
                     t_end=80e-6, tolerance_sigma=0.01, d=D, tail=0.1, tau=TAU, collision="bgk",
                     precision="f64", radius_offset_lu=0.0) -> Record:
    """Figure 4 in a fully coupled run: periodic box of ``box_d``·d per side, sphere 0 fixed, sphere
    1 (free) under the pair DLVO force (A131 = ``hamaker``) and a constant body force
    F_g = F_a,p-p/``ratio`` pulling it away, started at ζ0 = 0.62σ from fluid at rest; damped by
    the LBM fluid only. value = mean ζ over the last ``tail`` fraction of ``t_end`` (σ); passed when
    |value − 0.66| ≤ 0.01σ and the peak-to-peak ζ over that window is ≤ 0.01σ (settled). n_sub from
    :func:`solver.dem.choose_n_sub` (DLVO-curvature / contact bounds). Stand-alone (Stokes-drag)
    DEM value and the analytic balance in details. Torque not applied.
    Fine case: d/δx = 10 (50³ nodes), 80 µs (≈ 1900 LBM steps). ``tau``, ``collision``,
    ``precision`` select the LBM (δt follows τ); ``radius_offset_lu`` the calibrated
    hydrodynamic radius (ΔR, δx; 0 = nominal)."""
    t0 = time.perf_counter()
    dtype = _dtype(precision)
    N = int(resolution)
    u = scene_units(d, N, tau=tau)
    n = int(round(box_d * N))
    L = n * u.dx_si
    fa = dlvo.max_adhesion_force("pair", hamaker, d)
    fg = fa / ratio
    sep = d + zeta0_sigma * SIGMA
    st = make_state([[0.5 * L - sep / 2, L / 2, L / 2], [0.5 * L + sep / 2, L / 2, L / 2]], d / 2,
                    RHO_RATIO * RHO_F, fixed=[1, 0])
    pull = np.zeros((2, 3))
    pull[1, 0] = fg
    n_sub, reason = choose_n_sub(0.0, u.dt_si, d, 1e-3, hamaker_pair=hamaker)
    cs = CoupledSystem.periodic_box((n, n, n), u, st, tau=tau, collision=collision, n_sub=n_sub,
                                    dtype=dtype, params=DEMParams(hamaker_pair=hamaker),
                                    extra_force=lambda s: pull, radius_offset_lu=radius_offset_lu)
    steps = int(math.ceil(t_end / u.dt_si))
    ts, zs, fh = [0.0], [zeta0_sigma], [0.0]
    for k in range(steps):
        cs.step(1)
        ts.append(cs.t_si)
        zs.append(_gap_pair(cs.state) / SIGMA)
        fh.append(cs.hydro_force_si[1, 0])
        if not math.isfinite(zs[-1]):
            raise FloatingPointError("figure 4: non-finite separation")
    zs = np.array(zs)
    k0 = int((1 - tail) * len(zs))
    zeta = float(zs[k0:].mean())
    p2p = float(zs[k0:].max() - zs[k0:].min())
    standalone = _dem.figure4_equilibrium(hamaker, ratio, zeta0_sigma, d, t_end=t_end)
    passed = abs(zeta - 0.66) <= tolerance_sigma and p2p <= tolerance_sigma
    return Record(f"coupled_figure4_in_fluid_N{N}", GROUP, zeta, 0.66, tolerance_sigma, "sigma (absolute)",
                  passed,
                  {"peak_to_peak_tail_sigma": p2p, "analytic_equilibrium_sigma":
                   _dem.equilibrium_zeta(hamaker, ratio, d) / SIGMA,
                   "standalone_dem_sigma": standalone.value, "F_a_N": fa, "F_g_N": fg,
                   "final_hydro_force_over_Fg": float(fh[-1] / fg), "n_sub": n_sub,
                   "n_sub_reason": reason, "resolution": N, "box_d": box_d, "steps": steps,
                   "apply_torque": False, "tau": tau, "collision": collision,
                   "precision": precision, "radius_offset_lu": radius_offset_lu, "t_s": _sub(ts),
                   "zeta_sigma": _sub(zs),
                   "wall_s": time.perf_counter() - t0})


@register(GROUP, quick=True)
def figure4_quick() -> Record:
    """Coarse figure 4: d/δx = 6, 3d box, 40 µs; same criteria as the fine case."""
    return figure4_in_fluid(resolution=6, box_d=3, t_end=40e-6)


@register(GROUP, quick=False)
def figure4_fine() -> Record:
    """Figure 4 in fluid at d/δx = 10, 5d periodic box, 80 µs."""
    return figure4_in_fluid()


# ----------------------------------------------------------------------------------------------
# 4. Figure 5 in fluid
# ----------------------------------------------------------------------------------------------
def figure5_in_fluid_trajectory(ad_w, n_sub, hamaker=8.4e-21, zeta0_sigma=0.6, n_lbm=400,
                                resolution=10, box_d=5, d=D):
    """One figure-5 run in fluid: a sphere ζ0 = 0.6σ above the lower wall of a flat channel
    ``box_d``·d wide (walls = solid nodes with halfway bounce-back at the DEM's planes x = 0 and
    x = box_d·d; periodic y, z over box_d·d), initial velocity V0 = F_a/(Ad_w 3πρνd) toward the
    wall (fluid at rest), wall DLVO (A132 = ``hamaker``), LBM hydrodynamic force held over the
    ``n_sub`` DEM sub-steps of each LBM step of the scene (δt of d/δx = ``resolution``).
    Returns (t [s], ζ [m]) per LBM step."""
    N = int(resolution)
    u = scene_units(d, N)
    w = int(round(box_d * N))
    solid = flat_channel(w, w, w)
    fluid = Fluid(solid.shape, TAU, collision="bgk", solid=solid, psm=True)
    r = d / 2
    v0 = v0_from_adhesion(ad_w, hamaker, d)
    st = make_state([[r + zeta0_sigma * SIGMA, 0.5 * w * u.dx_si, 0.5 * w * u.dx_si]], r,
                    RHO_RATIO * RHO_F, velocity=[[-v0, 0, 0]])
    dem = DEM(st, DEMParams(hamaker_wall=hamaker), Geometry(w * u.dx_si, w * u.dx_si, w * u.dx_si))
    cs = CoupledSystem(fluid, dem, u, o_x=1, n_sub=n_sub)
    t = np.empty(n_lbm + 1)
    z = np.empty(n_lbm + 1)
    t[0], z[0] = 0.0, zeta0_sigma * SIGMA
    for k in range(n_lbm):
        cs.step(1)
        t[k + 1] = cs.t_si
        z[k + 1] = cs.state.position[0, 0] - r
    if not np.all(np.isfinite(z)):
        raise FloatingPointError("figure 5: non-finite trajectory")
    return t, z


FIG5_AD = (70.0, 18.0, 9.0, 4.5)
FIG5_NSUB = (1, 2, 4, 8)


def figure5_in_fluid(ads=FIG5_AD, n_subs=FIG5_NSUB, n_ref=32, hamaker=8.4e-21, n_lbm=400,
                     resolution=10, box_d=5, error_tol=0.05, d=D, scan_ads=(),
                     scan_n_sub=8) -> list[Record]:
    """Figure 5 in fluid: trapped/escaped table against n_sub with the LBM fluid instead of the
    stand-alone Stokes drag. For each Ad_w: runs at each n_sub in ``n_subs`` and the reference
    ``n_ref``; trapped = ζ at the end (``n_lbm`` LBM steps) inside the outer zero of the wall force
    (:func:`solver.verification.dem.barrier_zeta`); trajectory error = max|ζ − ζ_ref| / max|ζ_ref|
    (as in the stand-alone case). The stand-alone DEM table (Stokes drag, same δt, same n_sub) is
    computed alongside. value = 1 if the in-fluid reference outcome equals the paper's (70, 18
    trapped; 9, 4.5 escaped), else 0; reference 1; passed = outcome as in the paper AND n_sub = 8
    matches the reference (outcome equal and error ≤ ``error_tol``) — the paper's claim that
    n_sub = 8 suffices for every Ad_w. Torque not applied.
    Fine case: d/δx = 10, 5d flat channel with 5d × 5d periodic cross-section, 400 LBM steps.

    ``scan_ads``: further Ad_w run at ``scan_n_sub`` only; with them a record
    ``figure5_in_fluid_threshold`` locates the capture threshold (between the largest escaped and
    the smallest trapped Ad_w of all runs at that n_sub) against the paper's bracket (9 escaped,
    18 trapped; reference = √(9·18)); passed when the in-fluid bracket lies inside [9, 18]. The
    stand-alone outcomes at the same Ad_w are in its details."""
    t0 = time.perf_counter()
    zb = _dem.barrier_zeta(hamaker, d)
    dt_lbm = scene_units(d, resolution).dt_si
    out = []
    for ad in ads:
        ns_all = sorted(set(n_subs) | {n_ref})
        runs = {ns: figure5_in_fluid_trajectory(ad, ns, hamaker, n_lbm=n_lbm,
                                                resolution=resolution, box_d=box_d, d=d)
                for ns in ns_all}
        alone = {ns: _dem.figure5_trajectory(ad, ns, hamaker, n_lbm=n_lbm, d=d,
                                             dt_lbm=scene_units(d, resolution).dt_si)
                 for ns in ns_all}
        z_ref = runs[n_ref][1]
        scale = float(np.max(np.abs(z_ref)))
        ref_trapped = bool(z_ref[-1] < zb)
        table = []
        for ns in ns_all:
            z = runs[ns][1]
            za = alone[ns][1]
            err = float(np.max(np.abs(z - z_ref)) / scale)
            trapped = bool(z[-1] < zb)
            table.append({"n_sub": ns, "trapped": trapped, "error": err,
                          "match": trapped == ref_trapped and err <= error_tol,
                          "zeta_final_sigma": float(z[-1] / SIGMA),
                          "zeta_min_sigma": float(z.min() / SIGMA),
                          "standalone_trapped": bool(za[-1] < zb),
                          "standalone_zeta_final_sigma": float(za[-1] / SIGMA)})
        paper_outcome = _dem.FIG5_PAPER[ad][0] if ad in _dem.FIG5_PAPER else None
        got = "trapped" if ref_trapped else "escaped"
        row8 = next((r for r in table if r["n_sub"] == 8), None)
        ok = (paper_outcome is None or got == paper_outcome) and (row8 is None or row8["match"])
        out.append(Record(f"coupled_figure5_in_fluid_Ad{ad:g}", GROUP,
                          float(paper_outcome is None or got == paper_outcome), 1.0, 0.0,
                          "1 = reference outcome as in the paper", bool(ok),
                          {"Ad_w": ad, "V0_m_s": v0_from_adhesion(ad, hamaker, d),
                           "hamaker_J": hamaker, "n_ref": n_ref, "reference_outcome": got,
                           "paper_outcome": paper_outcome,
                           "standalone_reference_outcome":
                               "trapped" if alone[n_ref][1][-1] < zb else "escaped",
                           "barrier_zeta_sigma": zb / SIGMA, "table": table,
                           "resolution": resolution, "box_d": box_d, "apply_torque": False,
                           "trajectories": {str(ns): {"t_s": _sub(runs[ns][0], 200),
                                                      "zeta_m": _sub(runs[ns][1], 200)}
                                            for ns in ns_all}}))
    if scan_ads:
        outcome = {}
        for r in out:
            row = next((t for t in r.details["table"] if t["n_sub"] == scan_n_sub), None)
            if row is not None:
                outcome[r.details["Ad_w"]] = (row["trapped"], row["standalone_trapped"])
        for ad in scan_ads:
            z = figure5_in_fluid_trajectory(ad, scan_n_sub, hamaker, n_lbm=n_lbm,
                                            resolution=resolution, box_d=box_d, d=d)[1]
            za = _dem.figure5_trajectory(ad, scan_n_sub, hamaker, n_lbm=n_lbm, d=d, dt_lbm=dt_lbm)[1]
            outcome[float(ad)] = (bool(z[-1] < zb), bool(za[-1] < zb))
        ads_sorted = sorted(outcome)
        esc = [a for a in ads_sorted if not outcome[a][0]]
        trp = [a for a in ads_sorted if outcome[a][0]]
        lo = max(esc) if esc else float("nan")
        hi = min(trp) if trp else float("nan")
        monotone = not esc or not trp or max(esc) < min(trp)
        thr = math.sqrt(lo * hi) if esc and trp else float("nan")
        out.append(Record("coupled_figure5_in_fluid_threshold", GROUP, thr, math.sqrt(9.0 * 18.0), 0.0,
                          "Ad_w capture threshold (geometric mid of bracket)",
                          bool(monotone and esc and trp and lo >= 9.0 and hi <= 18.0),
                          {"bracket": [lo, hi], "paper_bracket": [9.0, 18.0], "n_sub": scan_n_sub,
                           "monotone": monotone,
                           "outcomes": {str(a): {"trapped": outcome[a][0],
                                                 "standalone_trapped": outcome[a][1]}
                                        for a in ads_sorted},
                           "standalone_threshold_note": "stand-alone DEM (Stokes drag) threshold "
                           "Ad_w ≈ 30–34 (solver.verification.dem.figure5)"}))
    for r in out:
        r.details["wall_s_all"] = time.perf_counter() - t0
    return out


@register(GROUP, quick=True)
def figure5_quick() -> list[Record]:
    """Coarse figure 5: d/δx = 10 time step, a 2d flat channel with 2d × 2d cross-section,
    Ad_w = 70 and 4.5 at n_sub = 1 and 8 against n_sub = 16, 200 LBM steps."""
    return figure5_in_fluid(ads=(70.0, 4.5), n_subs=(1, 8), n_ref=16, n_lbm=200, box_d=2)


@register(GROUP, quick=False)
def figure5_fine() -> list[Record]:
    """Figure 5 in fluid: Ad_w = 70, 18, 9, 4.5; n_sub = 1, 2, 4, 8 against 32; d/δx = 10; capture
    threshold scan at Ad_w = 5, 6, 7, 8 (n_sub = 8)."""
    return figure5_in_fluid(scan_ads=(5.0, 6.0, 7.0, 8.0))


# ----------------------------------------------------------------------------------------------
# 5. §3.4 / figure 11: critical mean velocity for surface attachment
# ----------------------------------------------------------------------------------------------
FIG11_HAMAKER = (2.0e-21, 4.5e-21, 8.4e-21, 18.7e-21)  # table 1 A132
FIG11_WD = (1.8, 2.4)
FIG11_D = (5e-6, 7.5e-6, 10e-6)
FIG11_PAPER_RANGE = (0.017, 0.202)  # m s⁻¹, §3.4


def gradient_to_lu(G_si, units: LatticeUnits):
    """Pressure gradient / body-force density G (Pa m⁻¹ = N m⁻³) in lattice units:
    G δx³ / (ρ δx⁴/δt²) = G δt²/(ρ δx)."""
    return G_si * units.dt_si ** 2 / (units.rho_si * units.dx_si)


class AttachmentCell:
    """Reduced test-cell section of §3.4: one rectangular ridge pair (a/d = ``a_d``, length 1d,
    centred at z = l/2) in a channel of width w (recessed plane to opposing ridge, docs/design.md §3),
    periodic over h in y and l in z, at d/δx = ``resolution``. The particle-free flow at a
    reference gradient is developed once (``develop``) and scaled linearly with G for each run
    (Stokes flow; the particle's own disturbance develops within each run)."""

    def __init__(self, w_d=1.8, d=D, resolution=10, a_d=0.1, h_d=2.0, l_d=3.0):
        self.w_d, self.d, self.N = w_d, d, int(resolution)
        self.cell = test_cell(w_d=w_d, a_d=a_d, n_ridges=1, ridge_length_d=1.0, h_d=h_d, l_d=l_d,
                              resolution=self.N)
        self.units = scene_units(d, self.N)
        self.u_ref = None
        self.G_ref = None

    def develop(self, v_mean_ref=0.05, tol=1e-6, chunk=500, max_steps=40000):
        """Steady particle-free flow at ⟨v⟩ = ``v_mean_ref`` (m s⁻¹): u field (lattice units)."""
        u = self.units
        G = pressure_gradient(v_mean_ref, self.w_d * self.d, u.rho_si, NU)
        fl = Fluid(self.cell.shape, TAU, collision="bgk", body_force=gradient_to_lu(G, u),
                   solid=self.cell.solid)
        prev = None
        while fl.time < max_steps:
            fl.step(chunk)
            uz = float(fl.fields()[1][2].mean())
            if prev is not None and abs(uz - prev) <= tol * abs(uz):
                break
            prev = uz
        self.u_ref = fl.fields()[1]
        self.G_ref = G
        return self

    def ridge(self):
        """(z of the lower ridge's upstream face, ridge height a) in m."""
        b = self.cell.ridge_boxes
        lower = b[b[:, 0] == 0.0][0]
        return lower[4] * self.units.dx_si, lower[1] * self.units.dx_si

    def run(self, v_mean, hamaker, horizon_visc=2.5, zeta0_sigma=0.6, hold_visc=1.0):
        """One run at ⟨v⟩ = ``v_mean`` (m s⁻¹, G = 12ρν⟨v⟩/w² on fluid and, per volume, on the
        particle): the particle sits ζ0 from the lower recessed plane, touching the upstream
        corner of the lower ridge; wall DLVO with A132 = ``hamaker``. It is held in place
        (prescribed at rest) for ``hold_visc`` d²/ν while the flow adjusts around it (no
        impulsive start), then released. Detached when, within ``horizon_visc`` d²/ν after the
        release, its gap to the plane exceeds the DLVO cutoff (100 nm: the adhesion is lost and
        only the flow acts), or its centre passes the ridge corner, or it leaves at the outlet.
        Returns (detached, info). Torque not applied."""
        if self.u_ref is None:
            self.develop()
        u, d = self.units, self.d
        r = d / 2
        G = pressure_gradient(v_mean, self.w_d * d, u.rho_si, NU)
        fl = Fluid(self.cell.shape, TAU, collision="bgk", body_force=gradient_to_lu(G, u),
                   solid=self.cell.solid, psm=True, u0=self.u_ref * (G / self.G_ref))
        dx = u.dx_si
        b = self.cell.ridge_boxes * dx
        boxes = np.stack([b[:, [0, 2, 4]], b[:, [1, 3, 5]]], axis=1)
        geom = Geometry(self.cell.upper_plane_x * dx, self.cell.ny * dx, self.cell.nz * dx, boxes)
        z_face, a = self.ridge()
        xc = r + zeta0_sigma * SIGMA
        zc = z_face - math.sqrt(r * r - (xc - a) ** 2)
        st = make_state([[xc, 0.5 * geom.h, zc]], r, RHO_RATIO * RHO_F, fixed=[1])
        params = DEMParams(hamaker_wall=hamaker)
        fa = dlvo.max_adhesion_force("wall", hamaker, d)
        ad_w = fa / stokes_drag(v_mean, d)
        n_sub, reason = choose_n_sub(ad_w, u.dt_si, d, v_mean, hamaker_wall=hamaker)
        cs = CoupledSystem(fl, DEM(st, params, geom), u, o_x=self.cell.origin_x, n_sub=n_sub,
                           body_force_per_volume_si=[0.0, 0.0, G])
        t_visc = d * d / NU / u.dt_si
        cs.step(int(math.ceil(hold_visc * t_visc)))
        f_hold = cs.hydro_force_si[0].copy()
        cs.state.fixed[0] = 0
        steps = int(math.ceil(horizon_visc * t_visc))
        cutoff = params.dlvo.cutoff
        detached = False
        k = 0
        zmax = 0.0
        for k in range(steps):
            cs.step(1)
            s = cs.state
            gap = s.position[0, 0] - r
            zmax = max(zmax, gap)
            if not s.alive[0] or gap > cutoff or s.position[0, 2] >= z_face:
                detached = True
                break
            if not np.all(np.isfinite(s.position)):
                raise FloatingPointError("figure 11: non-finite particle state")
        s = cs.state
        return detached, {"steps": k + 1, "Ad_w": ad_w, "n_sub": n_sub,
                          "hydro_force_at_release_N": f_hold.tolist(),
                          "z_disp_over_d": float((s.position[0, 2] - zc) / d),
                          "zeta_max_sigma": float(zmax / SIGMA),
                          "zeta_final_sigma": float((s.position[0, 0] - r) / SIGMA)}


def critical_velocity(cell: AttachmentCell, hamaker, rel_tol=0.1, horizon_visc=2.5, a_d=0.1):
    """⟨v⟩* (m s⁻¹) by geometric bisection between an attached and a detached run, starting from
    the torque-balance estimate F_a·(F_drag/F_a of :func:`asperity_lever_ratio`)/(drag per ⟨v⟩
    of :func:`wall_shear_drag_coeff`), bracket ×/÷ 3 (widened if needed), to relative width
    ``rel_tol``. Returns (v*, bracket (lo, hi), runs)."""
    fa = dlvo.max_adhesion_force("wall", hamaker, cell.d)
    v_est = fa * asperity_lever_ratio(a_d) / wall_shear_drag_coeff(cell.w_d, cell.d)
    runs = []

    def go(v):
        det, info = cell.run(v, hamaker, horizon_visc)
        runs.append({"v_mean_m_s": v, "detached": det, **info})
        return det

    lo, hi = v_est / 3.0, v_est * 3.0
    for _ in range(3):
        if go(hi):
            break
        lo, hi = hi, hi * 3.0
    else:
        raise RuntimeError("figure 11: no detachment found")
    for _ in range(3):
        if not go(lo):
            break
        hi, lo = lo, lo / 3.0
    else:
        raise RuntimeError("figure 11: no attachment found")
    while hi / lo > 1.0 + rel_tol:
        mid = math.sqrt(lo * hi)
        if go(mid):
            hi = mid
        else:
            lo = mid
    return math.sqrt(lo * hi), (lo, hi), runs


def _linear_r2(x, y):
    """Coefficient of determination of the least-squares line y = k x + b."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    k, b = np.polyfit(x, y, 1)
    res = y - (k * x + b)
    return float(1.0 - res @ res / np.sum((y - y.mean()) ** 2)), float(k), float(b)


def figure11_attachment(hamakers=FIG11_HAMAKER, w_ds=FIG11_WD, diameters=FIG11_D, resolution=10,
                        h_d=2.0, l_d=3.0, rel_tol=0.1, horizon_visc=2.5, r2_min=0.95,
                        rel_tol_d=0.02) -> list[Record]:
    """§3.4 / figure 11, reduced: ⟨v⟩* at which a particle resting at a ridge (held by the wall
    DLVO force) is detached, by bisection over the driving gradient G (⟨v⟩ = Gw²/(12ρν)).

    Reduced against the paper: a test-cell section with one ridge pair (l = ``l_d``·d, h =
    ``h_d``·d periodic, so the particle has periodic images h apart in y and l apart in z), the
    particle-free flow scaled from one developed field, the particle held for d²/ν before its
    release, a detachment horizon of ``horizon_visc`` d²/ν after it (detached = adhesion lost:
    gap to the plane beyond the 100 nm DLVO cutoff), and bisection to ``rel_tol`` relative width. d/δx = 10 for every d (as the paper holds
    the resolution constant). Records: (a) for each w/d, ⟨v⟩* vs F_a,p-w at d = 5 µm: passed when
    ⟨v⟩* increases with F_a and a straight line fits with R² ≥ ``r2_min`` ("about linearly");
    (b) ⟨v⟩*(w/d = 2.4) > ⟨v⟩*(1.8) at every A132 (beyond the bisection width); (c) at A132 =
    8.4e-21 J, w/d = 1.8, ⟨v⟩* decreases with d (each step beyond the bisection width; this
    series is bisected to ``rel_tol_d`` = 2 % because the trend is weak: at fixed w/d and d/δx the
    Stokes-flow drag and F_a are both ∝ d, so only fluid inertia makes ⟨v⟩* fall with d). Torque
    not applied. The paper's range 0.017–0.202 m s⁻¹ is in details.

    Figure 11(b) scaling: F_a,p-w/d is constant to 1e-4 over d = 5–10 µm (all
    DLVO terms are Derjaguin, ∝ R) and at fixed w/d, a/d the Stokes drag is ∝ μ d ⟨v⟩, so
    ⟨v⟩* cannot depend on d in Stokes flow. The paper's explanation (drag "quadratic with both d
    and the channel velocity", an inertial drag) would give ⟨v⟩* ∝ d^-1/2, −29 % from 5 to 10 µm
    (details ``quadratic_drag_scaling_ratio``). Measured (d/δx = 10, 2 % bisection): ⟨v⟩* = 0.105,
    0.101, 0.098 m s⁻¹ at d = 5, 7.5, 10 µm (−6.6 %), at Re_p = ⟨v⟩*d/ν = 0.52, 0.76, 0.98; an
    Oseen factor 1 + 3Re/16 with Re from the undisturbed velocity at the centre (1.2⟨v⟩ at
    w/d = 1.8) predicts −8 %. The weak decrease is the inertia the lattice resolves; the paper's
    strong one is not what its own Re (< 1) implies."""
    t0 = time.perf_counter()
    out = []
    table = {}
    for wd in w_ds:
        cell = AttachmentCell(wd, D, resolution, h_d=h_d, l_d=l_d).develop()
        rows = []
        for A in hamakers:
            v, br, runs = critical_velocity(cell, A, rel_tol, horizon_visc)
            rows.append({"hamaker_J": A, "F_a_N": dlvo.max_adhesion_force("wall", A, D),
                         "v_star_m_s": v, "bracket": list(br), "runs": runs})
        table[wd] = rows
        fa = [r["F_a_N"] for r in rows]
        vs = [r["v_star_m_s"] for r in rows]
        r2, k, b = _linear_r2(fa, vs)
        inc = all(vs[i + 1] > vs[i] for i in range(len(vs) - 1))
        out.append(Record(f"coupled_figure11a_linear_wd{wd:g}", GROUP, r2, 1.0, 1.0 - r2_min,
                          "R^2 of v* = k F_a + b", bool(inc and r2 >= r2_min),
                          {"w_d": wd, "increasing": inc, "slope_m_s_per_N": k, "intercept_m_s": b,
                           "rows": rows, "paper_range_m_s": list(FIG11_PAPER_RANGE)}))
    if len(w_ds) >= 2:
        lo_w, hi_w = table[min(w_ds)], table[max(w_ds)]
        ok = [h["bracket"][0] > l["bracket"][1] for l, h in zip(lo_w, hi_w)]
        ratios = [h["v_star_m_s"] / l["v_star_m_s"] for l, h in zip(lo_w, hi_w)]
        out.append(Record("coupled_figure11a_wider_channel_higher", GROUP, min(ratios), 1.0, rel_tol,
                          f"min v*(w/d {max(w_ds):g}) / v*(w/d {min(w_ds):g}), must be > 1",
                          all(ok), {"ratios": ratios, "separated_brackets": ok}))
    rows_d = []
    for dd in diameters:
        cell = AttachmentCell(1.8, dd, resolution, h_d=h_d, l_d=l_d).develop()
        v, br, runs = critical_velocity(cell, 8.4e-21, rel_tol_d, horizon_visc)
        rows_d.append({"d_m": dd, "v_star_m_s": v, "bracket": list(br), "runs": runs,
                       "F_a_N": dlvo.max_adhesion_force("wall", 8.4e-21, dd),
                       "F_a_over_d_N_m": dlvo.max_adhesion_force("wall", 8.4e-21, dd) / dd,
                       "Re_p_at_v_star": v * dd / NU})
    dec = all(rows_d[i + 1]["bracket"][1] < rows_d[i]["bracket"][0] for i in range(len(rows_d) - 1))
    out.append(Record("coupled_figure11b_decreases_with_d", GROUP,
                      rows_d[-1]["v_star_m_s"] / rows_d[0]["v_star_m_s"], 1.0, rel_tol,
                      "v*(d max) / v*(d min), must be < 1", bool(dec),
                      {"rows": rows_d, "hamaker_J": 8.4e-21, "w_d": 1.8,
                       "stokes_scaling_ratio": 1.0,
                       "quadratic_drag_scaling_ratio": math.sqrt(min(diameters) / max(diameters)),
                       "scaling_note": "F_a ∝ d (Derjaguin); Stokes drag at fixed w/d ∝ μ d ⟨v⟩, "
                       "so v* is independent of d in Stokes flow; the paper's explanation (drag "
                       "quadratic in d and ⟨v⟩, i.e. inertial) gives v* ∝ d^-1/2"}))
    for r in out:
        r.details.update({"resolution": resolution, "h_d": h_d, "l_d": l_d,
                          "horizon_viscous_times": horizon_visc, "apply_torque": False,
                          "wall_s_all": time.perf_counter() - t0})
    return out


@register(GROUP, quick=False)
def figure11_fine() -> list[Record]:
    """§3.4 / figure 11, reduced (one ridge, h = 2d, l = 3d, d/δx = 10): slow (≈ 100 runs)."""
    return figure11_attachment()


@register(GROUP, quick=False)
def figure11_bracket(w_d=1.8, hamaker=8.4e-21, factor=3.0, horizon_visc=2.5, resolution=10,
                     h_d=2.0, l_d=3.0) -> Record:
    """Short check of the §3.4 set-up (two coupled runs: in the full set, not the quick one):
    at ⟨v⟩ = estimate/``factor`` the particle stays attached
    and at estimate·``factor`` it is detached (estimate from the figure 7 torque balance). Passed
    when both hold."""
    cell = AttachmentCell(w_d, D, resolution, h_d=h_d, l_d=l_d).develop()
    fa = dlvo.max_adhesion_force("wall", hamaker, D)
    v_est = fa * asperity_lever_ratio() / wall_shear_drag_coeff(w_d, D)
    lo = cell.run(v_est / factor, hamaker, horizon_visc)
    hi = cell.run(v_est * factor, hamaker, horizon_visc)
    ok = (not lo[0]) and hi[0]
    return Record("coupled_figure11_bracket", GROUP, float(ok), 1.0, 0.0,
                  "1 = attached at v/3 and detached at 3v", bool(ok),
                  {"v_estimate_m_s": v_est, "low": {"detached": lo[0], **lo[1]},
                   "high": {"detached": hi[0], **hi[1]}, "w_d": w_d, "hamaker_J": hamaker})
