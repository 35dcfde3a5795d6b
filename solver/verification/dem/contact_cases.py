"""DEM cases of the Hertz/Coulomb contact: restitution and contact duration of head-on impacts
against Hertz theory, and Coulomb friction (stick, slide, rolling, oblique impacts)."""
from __future__ import annotations

import math

import numpy as np

from solver.dem import DEM, DEMParams, Geometry, Material, hertz_contact_time, make_state
from solver.dem.sphere import sphere_mass
from ..registry import register
from .common import D, RHO_F, RHO_RATIO, Record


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
