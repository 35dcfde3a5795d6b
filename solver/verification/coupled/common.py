"""Formulas and helpers shared by the coupled verification cases: the scene's lattice units,
binary Stokes number, Stokes drag, lubrication (2.11), the adhesion velocity scale, the asperity
lever and wall-shear drag of §3.4, population precision, gaps and sampling (SI units)."""
from __future__ import annotations

import math

import numpy as np

from solver import dlvo
from solver.coupling.units import LatticeUnits
from solver.errors import ParameterError
from solver.trial.derive import lattice_time_step
from ..dem import D, NU, RHO_F, RHO_RATIO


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
