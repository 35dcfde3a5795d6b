"""The DEM's hard cases: a particle in table 1's stiffest wall well (A132 = 18.7e-21 J, Ad_w = 70)
pulled and pushed over long horizons at several n_sub."""
from __future__ import annotations

import math

import numpy as np

from solver import dlvo
from solver.dem import DEM, DEMParams, Geometry, Material, make_state
from solver.dem.substep import choose_n_sub
from ..registry import register
from .common import D, Record, SIGMA, lbm_dt, stokes_coeff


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
