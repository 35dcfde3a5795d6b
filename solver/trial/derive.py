"""Scene derivation: from the dimensionless groups (and scene constants) to SI and lattice values.

Units: SI unless a name ends in ``_lu`` (lattice units: δx = 1, δt = 1, ρ_f = 1). docs/design.md §3.
"""
from __future__ import annotations

import math

from ..errors import ParameterError
from ..lbm.lattice import viscosity_from_tau


def mean_velocity_from_stokes(St: float, nu: float, density_ratio: float, d: float) -> float:
    """⟨v⟩ = 9 St ν / ((ρ_p/ρ_f) d), inverting the Stokes number (2.10). m s⁻¹."""
    return 9.0 * St * nu / (density_ratio * d)


def stokes_from_mean_velocity(v_mean: float, nu: float, density_ratio: float, d: float) -> float:
    """St = (1/9)(ρ_p/ρ_f) ⟨v⟩ d / ν (2.10). Dimensionless."""
    return density_ratio * v_mean * d / (9.0 * nu)


def pressure_gradient(v_mean: float, w: float, rho_f: float, nu: float) -> float:
    """G from ⟨v⟩ = G w² / (12 ρ_f ν) (§2.1, below (2.7)): planar Poiseuille. Pa m⁻¹."""
    return 12.0 * rho_f * nu * v_mean / w ** 2


def mean_velocity_from_gradient(G: float, w: float, rho_f: float, nu: float) -> float:
    """⟨v⟩ = G w² / (12 ρ_f ν) (§2.1). m s⁻¹."""
    return G * w ** 2 / (12.0 * rho_f * nu)


def adhesion_number(F_a: float, rho_f: float, nu: float, d: float, v_mean: float) -> float:
    """Ad = F_a / (3π ρ_f ν d ⟨v⟩), (2.6) for walls and (2.7) for pairs. Dimensionless."""
    return F_a / (3.0 * math.pi * rho_f * nu * d * v_mean)


def lattice_time_step(d: float, resolution: int, nu: float, tau: float) -> float:
    """δt = ν* δx² / ν with δx = d/N (docs/design.md §3). s."""
    dx = d / resolution
    return viscosity_from_tau(tau) * dx * dx / nu


def derive(point: dict, scene) -> dict:
    """Derived SI and lattice parameters of one grid point.

    ``point`` holds the grid axes (w_d, St or G, Ad_w or A132, Ad_p or A131, mu, phi, optional d);
    ``scene`` is the campaign's scene (attribute access: resolution, d, rho_f, nu, tau,
    density_ratio, dlvo, ...). Returns a flat dict of floats; names carry ``_si``/``_lu``.
    """
    d = float(point.get("d", scene.d))
    rho_f, nu, N, tau = scene.rho_f, scene.nu, scene.resolution, scene.tau
    w = point["w_d"] * d
    if "G" in point:
        G = float(point["G"])
        v = mean_velocity_from_gradient(G, w, rho_f, nu)
        St = stokes_from_mean_velocity(v, nu, scene.density_ratio, d)
    else:
        St = float(point["St"])
        v = mean_velocity_from_stokes(St, nu, scene.density_ratio, d)
        G = pressure_gradient(v, w, rho_f, nu)
    dx = d / N
    dt = lattice_time_step(d, N, nu, tau)
    v_lu = v * dt / dx
    G_lu = G * dt * dt / (rho_f * dx)   # force per volume: kg m⁻² s⁻² → ρ δx/δt²
    out = {
        "d_si": d, "w_si": w, "v_mean_si": v, "St": St, "G_si": G,
        "dx_si": dx, "dt_si": dt, "tau": tau, "nu_lu": viscosity_from_tau(tau),
        "v_mean_lu": v_lu, "G_lu": G_lu, "mach_lu": v_lu * math.sqrt(3.0),
        "steps_per_D": d / (v * dt),
        "lbm_steps_estimate": scene.stop_D * d / (v * dt),
    }
    out.update(_electrostatics(point, scene, d, v))
    out.update(_substeps(point, scene, d, v, dt, out))
    return out


def material(point: dict, scene):
    """The DEM material of a point: scene.dem constants, μ from the grid, ρ_p = ratio × ρ_f."""
    from ..dem.materials import Material
    m = scene.dem
    return Material(youngs_modulus=m.youngs_modulus, poisson=m.poisson, restitution=m.restitution,
                    friction=float(point.get("mu", Material.friction)), density=scene.density_ratio * scene.rho_f)


def _substeps(point: dict, scene, d: float, v: float, dt: float, derived: dict) -> dict:
    """n_sub (DEM sub-steps per LBM step) and the bound that chose it (docs/design.md §4.6)."""
    from ..dem.substep import choose_n_sub
    from ..dlvo import DLVOConstants
    n_sub, reason = choose_n_sub(derived["Ad_w"], dt, d, v, hamaker_wall=derived["A132"],
                                 hamaker_pair=derived["A131"], material=material(point, scene),
                                 constants=DLVOConstants(**_dlvo_constants(scene)),
                                 n_sub_min=scene.n_sub_min)
    return {"n_sub": n_sub, "n_sub_reason": reason}


def _electrostatics(point: dict, scene, d: float, v: float) -> dict:
    from .. import dlvo

    consts = _dlvo_constants(scene)
    out = {}
    for kind, ad_key, a_key in (("wall", "Ad_w", "A132"), ("pair", "Ad_p", "A131")):
        if a_key in point:
            A = float(point[a_key])
            F_a = dlvo.max_adhesion_force(kind, A, d, **consts) if A > 0 else 0.0
            Ad = adhesion_number(F_a, scene.rho_f, scene.nu, d, v)
        else:
            Ad = float(point.get(ad_key, 0.0))
            if Ad > 0:
                try:
                    A = dlvo.hamaker_for_adhesion(kind, Ad, v, d, scene.rho_f, scene.nu, **consts)
                except ParameterError as exc:
                    raise ParameterError(ad_key, exc.message) from None
            else:
                A = 0.0
            F_a = Ad * 3.0 * math.pi * scene.rho_f * scene.nu * d * v
        out[ad_key] = Ad
        out[a_key] = A
        out[f"F_a_{kind}_si"] = F_a
    return out


def _dlvo_constants(scene) -> dict:
    c = scene.dlvo
    return {"kappa": c.kappa, "permittivity": c.permittivity, "psi": c.psi, "sigma": c.sigma,
            "cutoff": c.cutoff, "inner_ramp": c.inner_ramp}
