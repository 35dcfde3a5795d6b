"""Cross-check of the PSM sphere drag against lbmpy's PSM, an implementation written elsewhere
(lbmpy ≥ 1.3, ``pip install '.[bench]'``; the case reports itself skipped without it).

Both codes run the same problem of :func:`solver.verification.sphere_array.sphere_drag`: a simple cubic
array (one sphere in a periodic L³ box) driven by a body force G ẑ on the fluid, D3Q19, BGK
τ = 1, Guo forcing, Noble & Torczynski's PSM with B2 weighting B = ε(τ − ½)/((1 − ε) + τ − ½) and
the non-equilibrium bounce-back solid operator (lbmpy ``PSMConfig(solid_collision=1)``), the same
ε field (:func:`solver.lbm.psm.sphere_fields`, linear ε). lbmpy builds its kernel from its own
method description: the fluid collision and the Guo force are scaled by (1 − B) (relaxation
rate ω(1 − B), force (1 − B)G, velocity shift (1 − B)G/2), where this code applies
f⁺ = f + (1 − B)[Ω + S] + BΩ^s with ω, G and the shift G/2 (Noble & Torczynski write the fluid
part as (1 − B)Ω and leave the forcing open). At BGK τ = 1 the two differ only in how the body
force enters the partially covered nodes. K = G L³/(6πμaU) with U = Σ(1 − ε)u_z/L³ and
u = (Σ f c + G/2)/ρ is evaluated from each code's populations with the same formula.
"""
from __future__ import annotations

import math
import time

import numpy as np

from .sphere_array import ZICK_HOMSY_SC, hydrodynamic_radius, sphere_array_box, sphere_drag
from .steady import run_to_steady
from .registry import Record, register
from solver.lbm.psm import sphere_fields
from solver.lbm.lattice import viscosity_from_tau

CROSSCHECK_TOL = 0.01     # relative, K_ours/K_lbmpy − 1


def lbmpy_available() -> str | None:
    """None when lbmpy and pystencils import, else the reason they do not."""
    try:
        import lbmpy  # noqa: F401
        import pystencils  # noqa: F401
    except ImportError as exc:
        return f"lbmpy not installed ({exc}); pip install '.[bench]'"
    return None


class _LbmpyBox:
    """lbmpy D3Q19 SRT + Guo + PSM (NEBB) in a periodic L³ box, pull streaming (src/dst)."""

    def __init__(self, L, tau, G, B, us):
        import pystencils as ps
        from lbmpy import ForceModel, LBMConfig, LBMOptimisation, LBStencil, Method, Stencil
        from lbmpy.creationfunctions import create_lb_function
        from lbmpy.partially_saturated_cells import PSMConfig
        self.dh = dh = ps.create_data_handling(domain_size=(L, L, L), periodicity=(True, True, True),
                                               default_target=ps.Target.CPU)
        self.stencil = st = LBStencil(Stencil.D3Q19)
        src = dh.add_array("src", values_per_cell=19)
        dst = dh.add_array_like("dst", "src")
        fB = dh.add_array("B", values_per_cell=1)
        fus = dh.add_array("us", values_per_cell=3)
        cfg = LBMConfig(stencil=st, method=Method.SRT, relaxation_rate=1.0 / tau,
                        force_model=ForceModel.GUO, force=(0.0, 0.0, G), compressible=True,
                        psm_config=PSMConfig(fraction_field=fB, object_velocity_field=fus,
                                             solid_collision=1))
        self.kernel = create_lb_function(lbm_config=cfg, lbm_optimisation=LBMOptimisation(
            symbolic_field=src, symbolic_temporary_field=dst))
        self.sync = dh.synchronization_function(["src"])
        dh.cpu_arrays["B"][1:-1, 1:-1, 1:-1] = B
        dh.cpu_arrays["us"][1:-1, 1:-1, 1:-1] = np.moveaxis(us, 0, -1)
        self.c = np.array([tuple(int(x) for x in d) for d in st], float)
        w = np.array([{0: 1 / 3, 1: 1 / 18, 2: 1 / 36}[int(k)] for k in np.abs(self.c).sum(1)])
        dh.cpu_arrays["src"][...] = w          # rest state ρ = 1, u = 0
        dh.cpu_arrays["dst"][...] = w
        self.G = G
        self.time = 0

    def step(self, n):
        for _ in range(int(n)):
            self.sync()
            self.dh.run_kernel(self.kernel)
            self.dh.swap("src", "dst")
        self.time += int(n)

    def fields(self):
        """(ρ, u) in the frame of :meth:`solver.lbm.fluid.Fluid.fields`: u = (Σ f c + G/2)/ρ."""
        f = self.dh.cpu_arrays["src"][1:-1, 1:-1, 1:-1]
        rho = f.sum(axis=-1)
        j = np.einsum("xyzq,qa->axyz", f, self.c)
        j[2] += 0.5 * self.G
        return rho, j / rho


def lbmpy_sphere_drag(c: float, resolution: float, tau: float = 1.0, rtol_steady: float = 1e-7,
                      max_steps: int = 400_000) -> dict:
    """K of the simple cubic array at ``c`` computed by lbmpy (module docstring), with the
    definitions of :func:`solver.verification.sphere_array.sphere_drag`. Returns {"K", "rel_error" (vs
    Zick & Homsy), "a_hydrodynamic", "radius_deficit", "steps", "L", "a", "codegen_s", "run_s"}."""
    L, a = sphere_array_box(c, resolution)
    eps, B, us = sphere_fields((L, L, L), [(L / 2, L / 2, L / 2)], a, tau)
    G = 1e-6
    t0 = time.perf_counter()
    box = _LbmpyBox(L, tau, G, B, us)
    t1 = time.perf_counter()
    w = 1.0 - eps
    U = run_to_steady(box, lambda: float((w * box.fields()[1][2]).mean()), chunk=100,
                       rtol=rtol_steady, max_steps=max_steps)
    rho, _ = box.fields()
    mu = viscosity_from_tau(tau) * float(rho.mean())
    K = G * L ** 3 / (6 * math.pi * mu * a * U)
    ref = ZICK_HOMSY_SC[c]
    ah = hydrodynamic_radius(K, c, a, L, ref)
    return {"K": K, "rel_error": K / ref - 1.0, "a_hydrodynamic": ah, "radius_deficit": a - ah,
            "steps": box.time, "L": L, "a": a, "codegen_s": t1 - t0,
            "run_s": time.perf_counter() - t1}


def crosscheck(cs=(0.027, 0.125), resolution: int = 10, tau: float = 1.0,
               tol: float = CROSSCHECK_TOL) -> list[Record]:
    """One Record per c: value = K_ours/K_lbmpy − 1, reference 0, tolerance ``tol`` (absolute on
    the relative difference). Without lbmpy: one report-only Record saying why it was skipped."""
    why = lbmpy_available()
    if why is not None:
        return [Record(f"lbmpy_psm_crosscheck_d{resolution}", "lbm", math.nan, 0.0, tol,
                       "K_ours/K_lbmpy − 1 (abs. tol)", False, {"skipped": why},
                       report_only=True, note=f"skipped: {why}")]
    out = []
    for c in cs:
        ours = sphere_drag(c, resolution, tau)
        theirs = lbmpy_sphere_drag(c, resolution, tau)
        diff = ours.value / theirs["K"] - 1.0
        out.append(Record(
            f"lbmpy_psm_crosscheck_c{c:g}_d{resolution}", "lbm", diff, 0.0, tol,
            "K_ours/K_lbmpy − 1 (abs. tol)", bool(abs(diff) <= tol),
            {"K_ours": ours.value, "K_lbmpy": theirs["K"], "K_zick_homsy": ZICK_HOMSY_SC[c],
             "rel_error_ours": ours.details["rel_error"], "rel_error_lbmpy": theirs["rel_error"],
             "radius_deficit_ours": ours.details["radius_deficit"],
             "radius_deficit_lbmpy": theirs["radius_deficit"], "steps_ours": ours.details["steps"],
             "steps_lbmpy": theirs["steps"], "L": theirs["L"], "a": theirs["a"], "tau": tau,
             "lbmpy_codegen_s": theirs["codegen_s"], "lbmpy_run_s": theirs["run_s"]},
            note=f"ours K = {ours.value:.4f}, lbmpy K = {theirs['K']:.4f} (Zick & Homsy "
                 f"{ZICK_HOMSY_SC[c]}): {100 * diff:+.2f} %"))
    return out


@register("lbm", quick=False)
def lbmpy_crosscheck() -> list[Record]:
    """lbmpy's PSM against this code's at c = 0.027 and 0.125, d/δx 10, BGK τ 1: within 1 %."""
    return crosscheck()
