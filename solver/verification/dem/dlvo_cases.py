"""DEM cases of the DLVO law: table 1's maximum adhesion forces, and figure 4's equilibrium gap of
two spheres in vacuum."""
from __future__ import annotations

import numpy as np

from solver import dlvo
from solver.dem import DEM, DEMParams, Geometry, make_state
from ..registry import register
from .common import D, RHO_F, RHO_RATIO, Record, SIGMA, stokes_coeff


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
