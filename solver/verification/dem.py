"""Verification cases of the DEM and DLVO half: table 1, figure 4, restitution and Hertz
contact time, Coulomb friction, figure 5 (n_sub), cell lists vs brute force, hard cases.

Stand-alone: no LBM. Where a case needs the fluid's damping it uses the Stokes drag
F = −3πρ_f ν d v of the paper's water scene as a stand-in (said in each docstring). SI units.
"""
from __future__ import annotations

import math

import numpy as np

from solver import dlvo
from solver.dem import DEM, DEMParams, Geometry, Material, hertz_contact_time, make_state
from solver.dem.cells import find_pairs, find_pairs_brute
from solver.dem.sphere import sphere_mass, sphere_volume
from solver.trial.derive import lattice_time_step
from solver.dem.substep import choose_n_sub, paper_n_sub
from .registry import Record as _Record, register


def _clean(x):
    """Plain-Python copy of numbers/containers (numpy scalars → float/int/bool) for JSON."""
    if isinstance(x, dict):
        return {str(k): _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    if isinstance(x, np.ndarray):
        return _clean(x.tolist())
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        return float(x)
    return x


def Record(name, group, value, reference, tolerance, units, passed, details=None,
           report_only=False, note=""):
    """A :class:`solver.verification.registry.Record` with plain-Python fields (JSON-ready)."""
    return _Record(name, group, float(value), float(reference), float(tolerance), units,
                   bool(passed), _clean(details or {}), bool(report_only), str(note))

# The paper's scene (docs/design.md §3): water, d = 5 µm, d/δx = 10, ν* = 1/6.
D = 5e-6
RHO_F = 1000.0
NU = 1.0e-6
RHO_RATIO = 3.5
SIGMA = dlvo.SIGMA


def lbm_dt(d=D, resolution=10, nu=NU, tau=1.0):
    """LBM time step δt = ν* δx²/ν (s) of the scene (:func:`solver.trial.derive.lattice_time_step`)."""
    return lattice_time_step(d, resolution, nu, tau)


def stokes_coeff(d=D, rho_f=RHO_F, nu=NU):
    """Stokes drag coefficient 3πρ_f ν d (kg/s)."""
    return 3.0 * math.pi * rho_f * nu * d


# ----------------------------------------------------------------------------------------------
# 1. Table 1
# ----------------------------------------------------------------------------------------------
TABLE1 = [("wall", 2.0e-21, 1.94e-9), ("wall", 18.7e-21, 42.78e-9),
          ("pair", 2.0e-21, 0.97e-9), ("pair", 10.0e-21, 10.75e-9)]


@register("dem", quick=True)
def table1_adhesion(d=D, tolerance=0.005) -> list[Record]:
    """Maximum adhesion force vs table 1 (relative tolerance 0.5 %), d = 5 µm; plus F_a linear
    in d (F_a(10 µm)/F_a(5 µm) = 2 within 0.5 %)."""
    out = []
    for kind, a, ref in TABLE1:
        fa = dlvo.max_adhesion_force(kind, a, d)
        out.append(Record(f"table1_{kind}_A{a * 1e21:g}e-21", "dem", fa, ref, tolerance, "N",
                          abs(fa / ref - 1) <= tolerance,
                          {"zeta_at_max_over_sigma": dlvo.zeta_of_max_adhesion(kind, a, d) / SIGMA,
                           "rel_error": fa / ref - 1}))
    ratios = [dlvo.max_adhesion_force(k, a, 2 * d) / dlvo.max_adhesion_force(k, a, d)
              for k, a, _ in TABLE1]
    worst = max(ratios, key=lambda r: abs(r - 2))
    out.append(Record("table1_linear_in_d", "dem", worst, 2.0, tolerance, "ratio F_a(2d)/F_a(d)",
                      abs(worst / 2 - 1) <= tolerance, {"ratios": ratios}))
    return out


# ----------------------------------------------------------------------------------------------
# 2. Figure 4
# ----------------------------------------------------------------------------------------------
def equilibrium_zeta(hamaker=2e-21, ratio=1.22, d=D):
    """Analytic ζ (m) where the pair DLVO attraction balances a pull F_a/ratio (stable branch)."""
    from scipy.optimize import brentq

    fa = dlvo.max_adhesion_force("pair", hamaker, d)
    zmin = dlvo.zeta_of_max_adhesion("pair", hamaker, d)
    g = lambda z: dlvo.force("pair", z, hamaker, d) + fa / ratio
    lo = dlvo.INNER_RAMP * SIGMA
    return brentq(g, lo * (1 + 1e-9), zmin)


@register("dem", quick=True)
def figure4_equilibrium(hamaker=2e-21, ratio=1.22, zeta0_sigma=0.62, d=D, t_end=80e-6,
                        dt=2e-9, tolerance_sigma=0.01) -> Record:
    """Figure 4: a sphere held by the pair DLVO force (A131 = 2e-21 J) of a fixed sphere against a
    constant pull F_g = F_a/1.22, started at ζ0 = 0.62σ and damped by Stokes drag (stand-in for
    the fluid), settles at ζ = 0.66σ ± 0.01σ (absolute). Trajectory in details."""
    fa = dlvo.max_adhesion_force("pair", hamaker, d)
    fg = fa / ratio
    r = d / 2
    x0 = 10 * d
    st = make_state([[x0, 5 * d, 5 * d], [x0 + d + zeta0_sigma * SIGMA, 5 * d, 5 * d]], r,
                    RHO_RATIO * RHO_F, fixed=[1, 0])
    dem = DEM(st, DEMParams(hamaker_pair=hamaker), Geometry(x_hi=20 * d, h=10 * d, l=10 * d))
    c = stokes_coeff(d)
    fext = np.zeros((2, 3))
    ts, zs = [], []
    nsteps = int(round(t_end / dt))
    for k in range(nsteps):
        fext[1, 0] = fg - c * st.velocity[1, 0]
        dem.step(fext, dt, 1)
        if k % 20 == 0:
            ts.append(dem.t)
            zs.append((st.position[1, 0] - st.position[0, 0] - d) / SIGMA)
    zeta = (st.position[1, 0] - st.position[0, 0] - d) / SIGMA
    return Record("figure4_equilibrium", "dem", zeta, 0.66, tolerance_sigma, "sigma (absolute)",
                  abs(zeta - 0.66) <= tolerance_sigma,
                  {"analytic_equilibrium_sigma": equilibrium_zeta(hamaker, ratio, d) / SIGMA,
                   "F_a_N": fa, "F_g_N": fg, "t_s": ts, "zeta_sigma": zs})


# ----------------------------------------------------------------------------------------------
# 3. Restitution and contact duration
# ----------------------------------------------------------------------------------------------
def head_on(kind, v, restitution=0.8, steps_per_contact=2000, d=D, material=None):
    """Dry head-on collision at impact speed v (m/s): (restitution, contact time / Hertz time).

    kind "wall": sphere on the plane x = 0; "pair": two equal spheres approaching at ±v/2.
    Vacuum (no fluid). dt = t_Hertz / steps_per_contact.
    """
    mat = material or Material(restitution=restitution)
    r = d / 2
    gap = 1e-12
    geom = Geometry(x_hi=40 * d, h=10 * d, l=10 * d)
    if kind == "wall":
        st = make_state([[r + gap, 5 * d, 5 * d]], r, mat.density, velocity=[[-v, 0, 0]])
        m_eff, r_eff = st.mass[0], r
        sep = lambda: st.position[0, 0] - r
        vrel = lambda: st.velocity[0, 0]
    else:
        st = make_state([[10 * d, 5 * d, 5 * d], [11 * d + gap, 5 * d, 5 * d]], r, mat.density,
                        velocity=[[v / 2, 0, 0], [-v / 2, 0, 0]])
        m_eff, r_eff = st.mass[0] / 2, r / 2
        sep = lambda: st.position[1, 0] - st.position[0, 0] - d
        vrel = lambda: st.velocity[1, 0] - st.velocity[0, 0]
    dem = DEM(st, DEMParams(material=mat), geom)
    tc = hertz_contact_time(m_eff, r_eff, mat.y_eff, v)
    dt = tc / steps_per_contact
    t_in = None
    s_prev = sep()
    for _ in range(10 * steps_per_contact):
        dem.step(None, dt, 1)
        s = sep()
        if s < 0 and t_in is None:  # interpolate the crossing times linearly
            t_in = dem.t - dt * s / (s - s_prev)
        if t_in is not None and s >= 0:
            t_out = dem.t - dt * s / (s - s_prev)
            return vrel() / v, (t_out - t_in) / tc
        s_prev = s
    raise RuntimeError("collision did not end")


@register("dem", quick=True)
def restitution(speeds=(1e-4, 1e-3, 1e-2, 1e-1), restitution=0.8, tolerance=0.01) -> list[Record]:
    """Dry head-on collisions, pair and wall, at impact speeds over three decades: restitution
    within 1 % (relative) of e = 0.8 at every speed (value = the worst speed)."""
    out = []
    for kind in ("wall", "pair"):
        es = [head_on(kind, v, restitution)[0] for v in speeds]
        worst = max(es, key=lambda e: abs(e - restitution))
        out.append(Record(f"restitution_{kind}", "dem", worst, restitution, tolerance, "-",
                          all(abs(e / restitution - 1) <= tolerance for e in es),
                          {"speeds_m_s": list(speeds), "restitution": es}))
    return out


@register("dem", quick=True)
def contact_duration(speeds=(1e-3, 1e-1), tolerance=0.01) -> list[Record]:
    """Contact duration of a nearly elastic collision (e = 0.999) vs Hertz 2.868 (m*²/(R*Y*²v))^{1/5}
    within 1 % (relative); the e = 0.8 ratio is reported in details (expected ≈ +3 %)."""
    out = []
    for kind in ("wall", "pair"):
        el = [head_on(kind, v, 0.999)[1] for v in speeds]
        damped = [head_on(kind, v, 0.8)[1] for v in speeds]
        worst = max(el, key=lambda x: abs(x - 1))
        out.append(Record(f"contact_duration_{kind}", "dem", worst, 1.0, tolerance,
                          "t_contact / t_Hertz", all(abs(x - 1) <= tolerance for x in el),
                          {"speeds_m_s": list(speeds), "ratio_e0.999": el, "ratio_e0.8": damped}))
    return out


# ----------------------------------------------------------------------------------------------
# 4. Coulomb friction
# ----------------------------------------------------------------------------------------------
def pressed_sphere(load_ratio, mu=0.5, f_normal=1e-7, at_contact=True, d=D, t_end=40e-6, dt=1e-9):
    """A sphere pressed on the plane x = 0 by F_n (N) with a tangential load P = load_ratio·μF_n
    along z, applied at the contact point (force at the centre + the matching external torque,
    ``at_contact=True``) or at the centre (the sphere can roll). Vacuum. Returns the final
    (|F_t| contact, F_n contact, z-velocity of the centre, contact-point slip velocity, ω_y,
    z-displacement of the centre since the load was applied (m))."""
    mat = Material(friction=mu)
    r = d / 2
    st = make_state([[r, 5 * d, 5 * d]], r, mat.density)
    dem = DEM(st, DEMParams(material=mat), Geometry(x_hi=10 * d, h=10 * d, l=100 * d))
    p = load_ratio * mu * f_normal
    fext = np.array([[-f_normal, 0.0, 0.0]])
    text = np.zeros((1, 3))
    n = int(round(t_end / dt))
    # first settle the normal contact, then apply the tangential load
    dem.step(fext, n * dt / 2, n // 2)
    z0 = st.position[0, 2]
    fext[0, 2] = p
    if at_contact:
        text[0, 1] = r * p  # torque of P applied at the contact point (−R x̂) × (P ẑ) = R P ŷ
    dem.step(fext, n * dt / 2, n // 2, t_ext=text)
    slip = st.velocity[0, 2] + r * st.omega[0, 1]  # contact point (−R x̂): v + ω × (−R x̂)
    return (abs(st.force[0, 2]), st.force[0, 0], st.velocity[0, 2], slip, st.omega[0, 1],
            st.position[0, 2] - z0)


def oblique_impact(ratio, mu=0.3, vn=1e-2, e=0.8, d=D, steps=4000):
    """Oblique impact on the plane x = 0 with tangential/normal speed ratio ``ratio``; vacuum.
    Returns (Δv_t/(μ(1+e)v_n), final contact-point slip / v_t0)."""
    mat = Material(friction=mu, restitution=e)
    r = d / 2
    vt = ratio * vn
    st = make_state([[r + 1e-12, 5 * d, 5 * d]], r, mat.density, velocity=[[-vn, 0, vt]])
    dem = DEM(st, DEMParams(material=mat), Geometry(x_hi=10 * d, h=10 * d, l=1000 * d))
    tc = hertz_contact_time(st.mass[0], r, mat.y_eff, vn)
    dt = tc / steps
    started = False
    for _ in range(10 * steps):
        dem.step(None, dt, 1)
        inside = st.position[0, 0] < r
        started |= inside
        if started and not inside:
            break
    dvt = st.velocity[0, 2] - vt
    slip = st.velocity[0, 2] + r * st.omega[0, 1]
    return -dvt / (mu * (1 + e) * vn), slip / vt


@register("dem", quick=True)
def coulomb(mu=0.5, tolerance=0.01) -> list[Record]:
    """Coulomb law: (a) tangential load P = 0.9 μF_n at the contact point → sticks: the centre
    moves at most 2 P/k_t (the elastic tangential spring, ≤ 2× overshoot of a step load) over
    20 µs, where free sliding would move it ½(P/m)t²; (b) 1.1 μF_n → slides with |F_t| = μ|F_n| within 1e-3
    relative; (c) load at the centre (free rolling): friction = 2P/7 while 2P/7 < μF_n (rolling
    without slip), relative tolerance 1 %; (d) oblique impacts: above the gross-sliding ratio
    v_t/v_n > 3.5 μ(1+e) the tangential impulse is μ × normal impulse (Δv_t = μ(1+e)v_n within
    ``tolerance``), below it the contact ends rolling (|Δv_t| < μ(1+e)v_n)."""
    out = []
    f_normal = 1e-7
    ft, fn, vz, slip, _, dz = pressed_sphere(0.9, mu, f_normal)
    mat = Material(friction=mu)
    r = D / 2
    delta = (f_normal / (4.0 / 3.0 * mat.y_eff * math.sqrt(r))) ** (2.0 / 3.0)
    k_t = 8.0 * mat.g_eff * math.sqrt(r * delta)
    p = 0.9 * mu * f_normal
    bound = 2 * p / k_t
    z_free = 0.5 * p / sphere_mass(RHO_RATIO * RHO_F, D / 2) * 20e-6 ** 2
    out.append(Record("coulomb_stick", "dem", abs(dz), bound, bound, "m (bound 2P/k_t)",
                      abs(dz) <= bound, {"F_t_N": ft, "F_n_N": fn, "slip_m_s": slip,
                                         "free_slide_displacement_m": z_free}))
    ft, fn, vz, slip, _, _ = pressed_sphere(1.1, mu)
    out.append(Record("coulomb_slide", "dem", ft / (mu * abs(fn)), 1.0, 1e-3, "|F_t|/(mu|F_n|)",
                      abs(ft / (mu * abs(fn)) - 1) <= 1e-3 and slip > 0, {"slip_m_s": slip}))
    # rolling: P at centre, 2P/7 < μF_n  ⇔ load_ratio < 3.5
    ft, fn, vz, slip, om, _ = pressed_sphere(2.0, mu, at_contact=False)
    p = 2.0 * mu * abs(fn)
    out.append(Record("coulomb_rolling", "dem", ft / (2 * p / 7), 1.0, tolerance,
                      "F_t / (2P/7)", abs(ft / (2 * p / 7) - 1) <= tolerance,
                      {"slip_over_v": slip / vz if vz else float("nan")}))
    mu_o = 0.3
    crit = 3.5 * mu_o * 1.8
    hi = oblique_impact(3 * crit, mu_o)
    lo = oblique_impact(0.3 * crit, mu_o)
    out.append(Record("oblique_sliding", "dem", hi[0], 1.0, tolerance, "dv_t/(mu(1+e)v_n)",
                      abs(hi[0] - 1) <= tolerance,
                      {"ratio": 3 * crit, "final_slip_over_vt0": hi[1]}))
    out.append(Record("oblique_rolling", "dem", lo[0], 1.0, 0.0, "dv_t/(mu(1+e)v_n), must be < 1",
                      lo[0] < 1.0, {"ratio": 0.3 * crit, "final_slip_over_vt0": lo[1]}))
    return out


# ----------------------------------------------------------------------------------------------
# 5. Figure 5: n_sub needed to resolve a rebound in the primary minimum
# ----------------------------------------------------------------------------------------------
FIG5_AD = (70.0, 32.0, 18.0, 9.0, 4.5)  # 32: the stand-alone analogue of the paper's 18 (see report)
FIG5_NSUB = (1, 2, 3, 4, 8, 16, 32, 100)  # sub-step counts of the sweep
# The paper's reading of figure 5: outcome at high resolution and the n_sub it calls adequate.
FIG5_PAPER = {70.0: ("trapped", 1), 18.0: ("trapped", 4), 9.0: ("escaped", 8), 4.5: ("escaped", 8)}


def figure5_trajectory(ad_w, n_sub, hamaker=8.4e-21, zeta0_sigma=0.6, n_lbm=400, d=D, dt_lbm=None):
    """One figure-5 run: a sphere ζ0 = 0.6σ from the plane x = 0 with V0 toward it, where
    V0 = F_a/(Ad_w 3πρνd) (Ad_w defined with V0), wall DLVO with A132 = ``hamaker``, Stokes drag
    −3πρνd v (stand-in for the fluid) evaluated once per LBM step and held over the n_sub
    sub-steps, base step = the LBM step of the paper scene. Returns (t [s], ζ [m]) per LBM step."""
    dt_lbm = dt_lbm or lbm_dt(d)
    fa = dlvo.max_adhesion_force("wall", hamaker, d)
    c = stokes_coeff(d)
    v0 = fa / (ad_w * c)
    r = d / 2
    st = make_state([[r + zeta0_sigma * SIGMA, 5 * d, 5 * d]], r, RHO_RATIO * RHO_F,
                    velocity=[[-v0, 0, 0]])
    dem = DEM(st, DEMParams(hamaker_wall=hamaker), Geometry(x_hi=20 * d, h=10 * d, l=10 * d))
    fext = np.zeros((1, 3))
    t = np.empty(n_lbm + 1)
    z = np.empty(n_lbm + 1)
    t[0], z[0] = 0.0, zeta0_sigma * SIGMA
    for k in range(n_lbm):
        fext[0, 0] = -c * st.velocity[0, 0]
        dem.step(fext, dt_lbm, n_sub)
        t[k + 1] = dem.t
        z[k + 1] = st.position[0, 0] - r
    return t, z


def barrier_zeta(hamaker=8.4e-21, d=D):
    """ζ (m) of the outer zero of the wall force (the top of the energy barrier beyond the
    primary minimum); a particle ending inside it is trapped."""
    from scipy.optimize import brentq

    zmin = dlvo.zeta_of_max_adhesion("wall", hamaker, d)
    z = np.geomspace(zmin, dlvo.CUTOFF * 0.999, 2000)
    f = dlvo.force("wall", z, hamaker, d)
    k = np.nonzero(f > 0)[0]
    if k.size == 0:
        return dlvo.CUTOFF
    return brentq(lambda x: dlvo.force("wall", x, hamaker, d), z[k[0] - 1], z[k[0]])


@register("dem", quick=False)
def figure5(ads=FIG5_AD, n_subs=FIG5_NSUB, hamaker=8.4e-21, n_lbm=400, error_tol=0.05) -> list[Record]:
    """Figure 5 table: for each Ad_w, trapped/escaped and the trajectory error against n_sub = 100
    (max |ζ − ζ_100| over the 400 LBM steps, relative to the reference's max |ζ|, as the paper's
    plots compare curves on their own scale; the absolute error in σ is also given) for each n_sub.
    A run "matches" when its outcome equals the n_sub = 100 one and its error ≤ ``error_tol``.
    value = the smallest n_sub from which every larger n_sub matches; reference = the paper's
    adequate n_sub; passed = the solver's chosen n_sub (max of the paper floor and its stability
    bounds at this Hamaker constant and V0) gives the n_sub = 100 outcome (trapped/escaped); its
    trajectory error is in details (``error_chosen``): near the capture threshold (Ad_w = 32 here)
    a recaptured particle bounces in the well and the bounce timing needs n_sub ≈ 32 to match to
    5 %, though the outcome is right from n_sub = 3. Trajectories in details."""
    zb = barrier_zeta(hamaker)
    dt = lbm_dt()
    out = []
    fa = dlvo.max_adhesion_force("wall", hamaker, D)
    for ad in ads:
        runs = {}
        for ns in sorted(set(n_subs) | {100}):
            t, z = figure5_trajectory(ad, ns, hamaker, n_lbm=n_lbm)
            runs[ns] = (t, z)
        t_ref, z_ref = runs[100]
        scale = np.max(np.abs(z_ref))
        table = []
        for ns in n_subs:
            t, z = runs[ns]
            err = float(np.max(np.abs(z - z_ref)) / scale)
            trapped = bool(z[-1] < zb)
            table.append({"n_sub": ns, "trapped": trapped, "error": err,
                          "error_sigma": float(np.max(np.abs(z - z_ref)) / SIGMA),
                          "match": trapped == bool(z_ref[-1] < zb) and err <= error_tol,
                          "zeta_final_sigma": float(z[-1] / SIGMA),
                          "zeta_min_sigma": float(z.min() / SIGMA)})
        adequate = None
        for row in sorted(table, key=lambda r: -r["n_sub"]):
            if row["match"]:
                adequate = row["n_sub"]
            else:
                break
        v0 = fa / (ad * stokes_coeff())
        n_chosen, reason = choose_n_sub(ad, dt, D, v0, hamaker_wall=hamaker)
        if n_chosen in runs:
            t, z = runs[n_chosen]
        else:
            t, z = figure5_trajectory(ad, n_chosen, hamaker, n_lbm=n_lbm)
        chosen_err = float(np.max(np.abs(z - z_ref)) / scale)
        chosen_ok = bool((z[-1] < zb) == (z_ref[-1] < zb))
        paper_outcome, paper_n = FIG5_PAPER.get(ad, (None, float("nan")))
        out.append(Record(
            f"figure5_Ad{ad:g}", "dem", float(adequate or np.nan), float(paper_n), error_tol,
            "n_sub (adequate)", chosen_ok,
            {"Ad_w": ad, "V0_m_s": v0, "hamaker_J": hamaker, "dt_lbm_s": dt,
             "barrier_zeta_sigma": zb / SIGMA,
             "reference_outcome": "trapped" if z_ref[-1] < zb else "escaped",
             "paper_outcome": paper_outcome, "paper_n_sub_rule": paper_n_sub(ad),
             "n_sub_chosen": n_chosen, "n_sub_reason": reason, "error_chosen": chosen_err,
             "table": table,
             "trajectories": {str(ns): {"t_s": runs[ns][0].tolist(), "zeta_m": runs[ns][1].tolist()}
                              for ns in runs}}))
    return out


# ----------------------------------------------------------------------------------------------
# 6. Cell lists vs brute force
# ----------------------------------------------------------------------------------------------
def random_packing(n, phi=0.45, d=D, seed=0, aspect=(2.0, 15.0, 20.0), polydisperse=0.0):
    """Random (overlapping allowed) positions of n spheres at nominal solid fraction phi in a box
    (x_hi, h, l) of the given aspect; returns (pos, radius, x_hi, h, l). Dense on purpose."""
    rng = np.random.default_rng(seed)
    r = 0.5 * d * (1 + polydisperse * (rng.random(n) - 0.5))
    vol = np.sum(sphere_volume(r)) / phi
    s = (vol / np.prod(aspect)) ** (1 / 3)
    x_hi, h, l = (a * s for a in aspect)
    pos = rng.random((n, 3)) * np.array([x_hi, h, l])
    return pos, r, x_hi, h, l


@register("dem", quick=True)
def cells_vs_brute(ns=(50, 400, 2000), seeds=(0, 1, 2), extra=100e-9) -> Record:
    """Cell lists give exactly the brute-force pair set (with periodic y) on dense random
    packings (φ = 0.45 nominal, mono- and polydisperse, with and without the DLVO range).
    value = number of mismatching pairs summed over all packings (reference 0, exact)."""
    mism = 0
    total = 0
    for n in ns:
        for seed in seeds:
            for poly in (0.0, 0.4):
                for ex in (0.0, extra):
                    pos, r, x_hi, h, l = random_packing(n, seed=seed, polydisperse=poly)
                    alive = np.ones(n, np.uint8)
                    a = set(zip(*find_pairs(pos, r, alive, x_hi, h, 0.0, l, ex)))
                    b = set(zip(*find_pairs_brute(pos, r, alive, h, ex)))
                    mism += len(a ^ b)
                    total += len(b)
    return Record("cells_vs_brute", "dem", float(mism), 0.0, 0.0, "pairs", mism == 0,
                  {"pairs_checked": total})


# ----------------------------------------------------------------------------------------------
# 7. Hard cases
# ----------------------------------------------------------------------------------------------
HARD_HAMAKER = 18.7e-21  # table 1's largest A132; Ad_w = 70 at d = 5 µm ⇔ ⟨v⟩ ≈ 0.013 m/s (St ≈ 0.025)


def _wall_potential(hamaker, d, n=200001):
    zg = np.linspace(1e-13, dlvo.CUTOFF, n)
    fg = dlvo.force("wall", zg, hamaker, d)
    u = np.concatenate([[0.0], np.cumsum(0.5 * (fg[1:] + fg[:-1]) * np.diff(zg))])
    return zg, u[-1] - u  # U(ζ) = ∫_ζ^cutoff F dζ'


def hard_case_run(n_sub, pull=0.0, push=0.0, hamaker=HARD_HAMAKER, n_lbm=100_000, d=D,
                  record_every=100):
    """A sphere in the primary minimum of the wall (A132 = 18.7e-21 J), vacuum, under a constant
    wall-normal force pull·F_a away from the wall (started at its equilibrium ζ_e) or push·F_a into
    it (started at the force minimum); n_lbm LBM steps of the paper scene at ``n_sub``.
    Returns dict: energy drift max(E) − E0 (J; E = kinetic + DLVO + Hertz potential + external
    work), |E0| scale, ζ range (m), finite flag, ζ_e."""
    from scipy.optimize import brentq

    mat = Material()
    r = d / 2
    fa = dlvo.max_adhesion_force("wall", hamaker, d)
    zmin = dlvo.zeta_of_max_adhesion("wall", hamaker, d)
    f_ext = (pull - push) * fa
    if pull > 0:
        ze = brentq(lambda z: dlvo.force("wall", z, hamaker, d) + pull * fa,
                    dlvo.INNER_RAMP * SIGMA * (1 + 1e-9), zmin)
        z0 = ze * (1 + 1e-4)
    else:
        ze = float("nan")
        z0 = zmin
    st = make_state([[r + z0, 5 * d, 5 * d]], r, mat.density)
    dem = DEM(st, DEMParams(hamaker_wall=hamaker), Geometry(20 * d, 10 * d, 10 * d))
    zg, ug = _wall_potential(hamaker, d)
    c_h = 8.0 / 15.0 * mat.y_eff * math.sqrt(r)

    def energy():
        x = st.position[0, 0]
        z = x - r
        v = st.velocity[0]
        ke = 0.5 * st.mass[0] * v @ v + 0.5 * st.inertia[0] * st.omega[0] @ st.omega[0]
        ue = np.interp(z, zg, ug) if z > 0 else ug[0]
        return ke + ue + c_h * max(-z, 0.0) ** 2.5 - f_ext * x

    dt = lbm_dt(d)
    fe = np.array([[f_ext, 0.0, 0.0]])
    e0 = energy()
    emax = e0
    zlo, zhi = z0, z0
    finite = True
    with np.errstate(all="ignore"):
        for _ in range(n_lbm // record_every):
            dem.step(fe, record_every * dt, record_every * n_sub)
            z = st.position[0, 0] - r
            if not np.isfinite(z):
                finite = False
                break
            emax = max(emax, energy())
            zlo, zhi = min(zlo, z), max(zhi, z)
    return {"energy_growth_J": float(emax - e0), "depth_J": float(abs(ug[0]) + fa * SIGMA),
            "zeta_min_sigma": zlo / SIGMA, "zeta_max_sigma": zhi / SIGMA, "finite": finite,
            "zeta_eq_sigma": ze / SIGMA, "F_a_N": fa}


@register("dem", quick=False)
def hard_cases(n_lbm=100_000, hamaker=HARD_HAMAKER, ad_w=70.0) -> list[Record]:
    """Hard cases at Ad_w = 70 (A132 = 18.7e-21 J, d = 5 µm, paper LBM step), vacuum, 10⁵ LBM
    steps at the chosen n_sub: (a) resting in the primary minimum, released at the force minimum;
    (b) held in the minimum against a pull of 0.6 F_a (the equilibrium sits where the DLVO force
    is stiffest, ≈1070 N/m); (c) pressed by 10 F_a. Pass: no NaN, ζ stays in the well (< 2.4σ)
    and the energy does not grow by more than 1e-3 of the well depth. Below the bound (n_sub = 1,
    ω δt ≈ 2.85 > 2 in (b)) the run is also reported (details) to show what goes wrong."""
    fa = dlvo.max_adhesion_force("wall", hamaker, D)
    v = fa / (ad_w * stokes_coeff())
    n_sub, reason = choose_n_sub(ad_w, lbm_dt(), D, v, hamaker_wall=hamaker)
    out = []
    for name, kw in (("rest", {}), ("pull0.6", {"pull": 0.6}), ("push10", {"push": 10.0})):
        res = hard_case_run(n_sub, hamaker=hamaker, n_lbm=n_lbm, **kw)
        below = hard_case_run(1, hamaker=hamaker, n_lbm=n_lbm, **kw) if n_sub > 1 else None
        ok = (res["finite"] and res["zeta_max_sigma"] < 2.4
              and res["energy_growth_J"] <= 1e-3 * res["depth_J"])
        out.append(Record(f"hard_{name}", "dem", res["energy_growth_J"], 0.0, 1e-3 * res["depth_J"],
                          "J (energy growth)", ok,
                          {"n_sub": n_sub, "reason": reason, **res, "below_bound_n_sub1": below}))
    return out
