"""§3.4 / figure 11 of the paper: the critical mean velocity ⟨v⟩* of a particle held on a ridge by
the wall DLVO force, by bisection over the driving pressure gradient in a reduced test-cell section."""
from __future__ import annotations

import math
import time

import numpy as np

from solver import dlvo
from solver.coupling.system import CoupledSystem
from solver.coupling.units import LatticeUnits
from solver.dem import DEM, DEMParams, Geometry, choose_n_sub, make_state
from solver.lbm.fluid import Fluid
from solver.lbm.geometry import test_cell
from solver.trial.derive import pressure_gradient
from ..dem import D, NU, RHO_F, RHO_RATIO, Record, SIGMA
from ..registry import register
from .common import (
    GROUP, TAU, asperity_lever_ratio, scene_units, stokes_drag, wall_shear_drag_coeff)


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
