"""Figure 5 of the paper in the stand-alone DEM: the n_sub needed to resolve a rebound in the
primary minimum, against the paper's reading and a high-resolution reference."""
from __future__ import annotations

import numpy as np

from solver import dlvo
from solver.dem import DEM, DEMParams, Geometry, make_state
from solver.dem.substep import choose_n_sub, paper_n_sub
from ..registry import register
from .common import D, RHO_F, RHO_RATIO, Record, SIGMA, lbm_dt, stokes_coeff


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
