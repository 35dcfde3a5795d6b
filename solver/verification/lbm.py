"""Verification cases of the LBM core. Each returns :class:`Record` (or a list).

All quantities in lattice units (δx = δt = ρ = 1) unless stated. Tolerances are relative unless
``units`` says otherwise; each case decides ``passed`` itself and never loosens its tolerance.

Cases:
1. :func:`poiseuille` — body-force-driven flow between flat walls; mean velocity vs G w²/(12ρν).
2. Zick & Homsy's sphere array: :mod:`solver.verification.sphere_array`.
3. :func:`mass_conservation`, :func:`force_balance` — mass to round-off over 10⁴ steps; body force
   vs wall shear (momentum exchange) in steady channel flow.
4. :func:`galilean_sphere`, :func:`moving_sphere_force` — no drag on a sphere moving with the
   flow; no spikes in the force history of a sphere moved across nodes.
"""
from __future__ import annotations

import math

import numpy as np

from solver.verification.registry import Record, register
from solver.verification.sphere_array import ZICK_HOMSY_SC
from solver.verification.steady import run_to_steady
from solver.lbm.fluid import Fluid, check_mach, check_tau
from solver.lbm.geometry import flat_channel
from solver.dem.sphere import sphere_volume
from solver.lbm.lattice import magic_parameter, viscosity_from_tau
from solver.lbm.psm import sphere_fields

def _channel(width, tau, collision, G, ny=3, nz=4, dtype=np.float64):
    check_tau(tau)
    nu = viscosity_from_tau(tau)
    check_mach(G * width ** 2 / (8.0 * nu), "body_force")
    s = flat_channel(int(width), ny, nz)
    return Fluid(s.shape, tau, collision=collision, body_force=G, solid=s, dtype=dtype)


def poiseuille_flux_error(width: int, magic: float) -> float:
    """The exact steady error of the lattice's mean velocity in body-force-driven plane Poiseuille
    flow between halfway-bounce-back walls ``width`` nodes apart: ⟨u⟩_nodes/(G w²/(12ρν)) − 1 =
    (8Λ − 1)/w², with Λ = :func:`solver.lbm.lattice.magic_parameter` (dimensionless).

    Two parts, both exact for BGK/TRT with Guo forcing (Ginzburg, Verhaeghe & d'Humières 2008,
    Commun. Comput. Phys. 3, 427: the steady solution is the parabola with a wall slip):
    - the node values are G/(2ρν)·[x(w − x) + (16Λ − 3)/12] at x = ½, 3/2, …: the slip vanishes
      at Λ = 3/16 (the wall exactly half-way);
    - the mean over the w nodes of the exact parabola exceeds its continuous mean w²/6 by 1/12
      (the midpoint rule with f'' = −2): 1/(2w²) relative, even at Λ = 3/16.
    So the case measures only the width in nodes and Λ: 1/w² for BGK τ = 1 (Λ = ¼), 1/(2w²) for
    TRT Λ = 3/16, and 0 at Λ = 1/8, where the slip cancels the quadrature (the profile is then
    not exact; the flux is)."""
    return (8.0 * magic - 1.0) / float(width) ** 2


def poiseuille(width: int = 18, tau: float = 1.0, collision: str = "bgk", G: float = 1e-6,
               tol: float = 0.01, dtype=np.float64, rtol_steady: float = 1e-10,
               max_steps: int = 400_000) -> Record:
    """Body-force-driven plane Poiseuille flow between halfway-bounce-back walls ``width`` apart.

    value: measured mean velocity (δx/δt); reference G w²/(12 ρ ν); tolerance ``tol`` relative.
    details: relative L2 error of the node profile vs G x(w − x)/(2ρν), steps to steady state, the
    signed error and the method's exact one (:func:`poiseuille_flux_error`, "exact_error").
    ``dtype``: populations float64 or float32 (f32 round-off stops the mean from settling to
    1e-10: pass a looser ``rtol_steady``, the steady-state criterion between 1000-step chunks,
    and/or ``max_steps``).
    """
    fl = _channel(width, tau, collision, G, dtype=dtype)
    sl = slice(1, width + 1)
    steady = run_to_steady(fl, lambda: float(fl.fields()[1][2, sl].mean()), chunk=1000,
                            rtol=rtol_steady, max_steps=max_steps)
    fl.step(fl.parity)  # natural layout
    rho, u = fl.fields()
    uz = u[2, sl].mean(axis=(1, 2))
    nu = fl.nu
    x = np.arange(width) + 0.5
    ua = G * x * (width - x) / (2.0 * nu)
    ref = G * width ** 2 / (12.0 * nu)
    val = float(uz.mean())
    l2 = float(np.sqrt(np.sum((uz - ua) ** 2) / np.sum(ua ** 2)))
    err = abs(val / ref - 1.0)
    name = f"poiseuille_{collision}_tau{tau:g}_w{width}" + ("_f32" if fl.dtype == np.float32 else "")
    return Record(name=name, group="lbm", value=val,
                  reference=ref, tolerance=tol, units="lattice velocity (rel. tol)",
                  passed=bool(err <= tol),
                  details={"rel_error": err, "profile_L2": l2, "steps": fl.time, "steady": steady,
                           "signed_error": val / ref - 1.0,
                           "exact_error": poiseuille_flux_error(width, magic_parameter(collision, tau))})


@register("lbm", quick=True)
def poiseuille_cases() -> list[Record]:
    """Case 1 of the module docstring: BGK τ = 1 and TRT τ = 0.6, 1.0, 1.5, 2.5 at w = 18 δx, 1 % tolerance."""
    out = [poiseuille(18, 1.0, "bgk")]
    for tau in (0.6, 1.0, 1.5, 2.5):
        out.append(poiseuille(18, tau, "trt"))
    return out


def _walled_box(shape=(12, 8, 16)):
    s = np.zeros(shape, np.uint8)
    s[0] = 1
    s[-1] = 1
    s[1, :, 4:8] = 1  # a ridge
    return s


@register("lbm", quick=True)
def mass_conservation(steps: int = 10_000, dtype=np.float64, tau: float = 0.8,
                      tol: float | None = None) -> Record:
    """Total mass over ``steps`` steps with walls, a ridge, a PSM sphere and a body force.

    value: |M(t) − M(0)|/M(0); reference 0; tolerance (absolute on the relative drift): the
    round-off bound ``steps`` × machine ε of float64 (≈ 2.2e-12 for 10⁴ steps, i.e. at most one
    ulp of relative mass error per step; the scheme conserves mass exactly in exact arithmetic),
    and 1e-5 for float32 populations (stored as f − w, summed in float64).
    """
    dtype = np.dtype(dtype)
    if tol is None:
        tol = steps * float(np.finfo(np.float64).eps) if dtype == np.float64 else 1e-5
    s = _walled_box()
    fl = Fluid(s.shape, tau, collision="trt", body_force=1e-5, solid=s, psm=True, dtype=dtype)
    eps, B, us = sphere_fields(s.shape, [(5.0, 4.0, 11.0)], 2.5, tau, origin_x=1.0,
                               periodic_x=False, velocities=[(0.0, 0.0, 0.01)])
    fl.set_psm(eps=eps, us=us)
    m0 = fl.total_mass()
    fl.step(steps)
    m1 = fl.total_mass()
    drift = abs(m1 - m0) / m0
    return Record(name=f"mass_conservation_{dtype.name}_{steps}", group="lbm", value=drift,
                  reference=0.0, tolerance=tol, units="relative mass drift (abs. tol)",
                  passed=bool(drift <= tol), details={"M0": m0, "M1": m1})


@register("lbm", quick=True)
def force_balance(width: int = 18, tau: float = 1.0, collision: str = "trt", G: float = 1e-6,
                  tol: float = 0.005) -> Record:
    """Steady channel flow: wall force (momentum exchange on the wall links) vs body force.

    value: F_wall,z; reference: G × number of fluid nodes; tolerance ``tol`` relative.
    """
    fl = _channel(width, tau, collision, G)
    sl = slice(1, width + 1)
    run_to_steady(fl, lambda: float(fl.fields()[1][2, sl].mean()), chunk=1000, rtol=1e-11)
    fl.step(fl.parity)
    Fw = fl.wall_force()
    nfluid = int((fl.solid == 0).sum())
    ref = G * nfluid
    err = abs(Fw[2] / ref - 1.0)
    return Record(name=f"force_balance_{collision}_tau{tau:g}", group="lbm", value=float(Fw[2]),
                  reference=ref, tolerance=tol, units="lattice force (rel. tol)",
                  passed=bool(err <= tol), details={"rel_error": err, "steps": fl.time,
                                                    "F_wall_x": float(Fw[0])})


@register("lbm", quick=True)
def galilean_sphere(resolution: int = 8, L: int = 16, velocity=(0.01, 0.0, 0.03), steps: int = 300,
                    tau: float = 1.0, tol: float = 1e-9) -> Record:
    """A PSM sphere moving (across nodes) with the uniform flow feels no drag.

    Fluid initialised uniform at ``velocity``, sphere velocity the same, moved every step.
    value: max_t |F|/F_St (F_St = 3π μ d |u| the Stokes drag at that speed); reference 0;
    tolerance ``tol`` absolute.
    """
    check_tau(tau)
    v = np.asarray(velocity, dtype=float)
    check_mach(float(np.linalg.norm(v)), "velocity")
    shape = (L, L, L)
    fl = Fluid(shape, tau, collision="bgk", psm=True, u0=v)
    pos = np.array([L / 2, L / 2, L / 2], float)
    a = resolution / 2.0
    Fst = 3 * math.pi * fl.nu * resolution * float(np.linalg.norm(v))
    worst = 0.0
    for _ in range(steps):
        eps, B, us = sphere_fields(shape, [pos], a, tau, velocities=[v])
        fl.set_psm(eps=eps, us=us)
        fl.step(1)
        F = fl.psm_force()
        worst = max(worst, float(np.linalg.norm(F)) / Fst)
        pos = pos + v
    return Record(name="galilean_sphere", group="lbm", value=worst, reference=0.0, tolerance=tol,
                  units="|F|/F_Stokes (abs. tol)", passed=bool(worst <= tol),
                  details={"steps": steps, "distance_moved": float(np.linalg.norm(v)) * steps})


@register("lbm", quick=True)
def moving_sphere_force(resolution: int = 8, L: int = 16, speed: float = 0.01,
                        direction=(1.0, 0.0, 2.0), tau: float = 1.0, spinup: int = 4000,
                        window: int = 400, tol: float = 0.05) -> Record:
    """Force history of a PSM sphere moved across nodes at constant velocity.

    Periodic box, sphere (d = ``resolution``) moved at ``speed`` along ``direction`` (oblique, so
    it crosses nodes in x and z); a body force along the same direction, sized by Zick & Homsy so
    the relative velocity is ≈ the sphere speed, keeps the fluid from co-moving. After ``spinup``
    steps, over ``window`` steps (4 node crossings at the defaults): value = max |F_∥ − ⟨F_∥⟩| /
    ⟨F_∥⟩ (F_∥ the force component along the motion); reference 0; tolerance ``tol`` absolute.
    """
    check_tau(tau)
    check_mach(speed, "speed")
    n = np.asarray(direction, float)
    n = n / np.linalg.norm(n)
    v = speed * n
    shape = (L, L, L)
    a = resolution / 2.0
    c = float(sphere_volume(a)) / L ** 3
    # K(c) by interpolation in the Zick & Homsy table (only to size G)
    cs = sorted(ZICK_HOMSY_SC)
    K = float(np.interp(c, cs, [ZICK_HOMSY_SC[x] for x in cs]))
    nu = viscosity_from_tau(tau)
    G = 6 * math.pi * nu * a * K * speed / L ** 3
    fl = Fluid(shape, tau, collision="bgk", psm=True, body_force=G * n)
    pos = np.array([L / 2, L / 2, L / 2], float)
    hist = []
    for t in range(spinup + window):
        eps, B, us = sphere_fields(shape, [pos], a, tau, velocities=[v])
        fl.set_psm(eps=eps, us=us)
        fl.step(1)
        if t >= spinup:
            hist.append(float(fl.psm_force() @ n))
        pos = pos + v
    h = np.array(hist)
    mean = float(h.mean())
    spike = float(np.max(np.abs(h - mean)) / abs(mean))
    return Record(name="moving_sphere_force", group="lbm", value=spike, reference=0.0,
                  tolerance=tol, units="max |F−⟨F⟩|/⟨F⟩ (abs. tol)", passed=bool(spike <= tol),
                  details={"mean_force": mean, "std_over_mean": float(h.std() / abs(mean)),
                           "node_crossings": speed * window, "window": window})
