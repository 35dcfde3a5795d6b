"""Figures 4 and 5 of the paper in fluid: the DLVO equilibrium gap of two spheres in a periodic box,
and trapped/escaped against n_sub for a sphere released at a flat channel wall."""
from __future__ import annotations

import math
import time

import numpy as np

from solver import dlvo
from solver.coupling.system import CoupledSystem
from solver.dem import DEM, DEMParams, Geometry, choose_n_sub, make_state
from solver.lbm.fluid import Fluid
from solver.lbm.geometry import flat_channel
from .. import dem as _dem
from ..dem import D, RHO_F, RHO_RATIO, Record, SIGMA
from ..registry import register
from .common import GROUP, TAU, _dtype, _gap_pair, _sub, scene_units, v0_from_adhesion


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
