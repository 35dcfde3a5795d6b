"""Cases the CUDA-simulator tests run in a child process (NUMBA_ENABLE_CUDASIM=1 must be set
before numba is imported, so they cannot run in pytest's own process): each runs the same
state through the CPU backend and the CUDA backend and returns the largest relative difference.
``python tests/cudasim_cases.py NAME...`` prints {name: {"err": ..., "seconds": ...}} as JSON."""
from __future__ import annotations

import json
import sys
import time

import numpy as np

import clogcampaign  # noqa: F401  (the project's Numba cache directory, before numba compiles)
from solver.lbm.lattice import C, W, Q


def _perturbed(shape, dtype, seed, u_amp=0.03):
    """Populations (19, nx, ny, nz) in the fluid's storage: equilibrium of a random flow plus a
    random non-equilibrium part (so every collision term matters)."""
    rng = np.random.default_rng(seed)
    rho = 1.0 + 0.02 * rng.standard_normal(shape)
    u = u_amp * rng.standard_normal((3,) + shape)
    u2 = 1.5 * (u ** 2).sum(0)
    f = np.empty((Q,) + shape)
    for i in range(Q):
        cu = C[i, 0] * u[0] + C[i, 1] * u[1] + C[i, 2] * u[2]
        f[i] = W[i] * rho * (1 + 3 * cu + 4.5 * cu * cu - u2) * (1 + 0.01 * rng.standard_normal(shape))
    shift = 1.0 if np.dtype(dtype) == np.float32 else 0.0
    return (f - shift * W[:, None, None, None]).astype(dtype)


def _pair(shape, dtype, seed, **kw):
    from solver.lbm.cuda_fluid import CudaFluid
    from solver.lbm.fluid import Fluid
    cpu = Fluid(shape, kw.pop("tau", 0.8), dtype=dtype, **kw)
    gpu = CudaFluid(shape, cpu.tau, dtype=dtype, collision=cpu.collision,
                    body_force=cpu.body_force, solid=cpu.solid, psm=cpu.psm,
                    superposition=cpu.superposition)
    f = _perturbed(shape, dtype, seed)
    for i in range(Q):
        cpu.f[i][...] = f[i]
    gpu.set_populations(f)
    return cpu, gpu


def _rel(cpu, gpu, mask=None):
    """max |f_gpu − f_cpu| / |f_cpu| over fluid nodes and populations (actual f, not f − w)."""
    shift = cpu.weight_shift * W[:, None, None, None]
    a = np.stack(cpu.f).astype(np.float64) + shift
    b = np.stack(gpu.f).astype(np.float64) + shift
    sel = np.broadcast_to(cpu.solid == 0, a.shape)
    return float(np.max(np.abs(b - a)[sel] / np.abs(a)[sel]))


def fluid_step(dtype, collision):
    shape = (6, 5, 8)
    cpu, gpu = _pair(shape, dtype, 1, tau=0.8 if collision == "trt" else 1.0, collision=collision,
                     body_force=(1e-5, -2e-5, 3e-5))
    cpu.step(2)
    gpu.step(2)
    return _rel(cpu, gpu)


def wall_step(dtype):
    from solver.lbm import geometry
    shape = (8, 4, 8)
    solid = np.zeros(shape, np.uint8)
    solid[0] = 1
    solid[-1] = 1
    solid[1, :, 3:5] = 1          # a ridge on the lower wall
    cpu, gpu = _pair(shape, dtype, 2, tau=0.9, collision="trt", body_force=(0.0, 0.0, 2e-5), solid=solid)
    del geometry
    cpu.step(4)
    gpu.step(4)
    return _rel(cpu, gpu)


def psm_step(dtype, superposition=False):
    """A sphere (R 2.3 δx) moving through a walled box: PSM update and force density."""
    from solver.lbm.psm import sphere_fields
    shape = (8, 8, 8)
    solid = np.zeros(shape, np.uint8)
    solid[0] = 1
    solid[-1] = 1
    cpu, gpu = _pair(shape, dtype, 3, tau=1.0, collision="bgk", body_force=(0.0, 0.0, 1e-5),
                     solid=solid, psm=True, superposition=superposition)
    worst = 0.0
    for step, centre in enumerate(([3.9, 4.2, 3.7], [4.0, 4.25, 3.8])):   # it moves between steps
        eps, _, us = sphere_fields(shape, [centre], 2.3, cpu.tau, velocities=[[0.002, -0.001, 0.01]],
                                   origin_x=0.0)
        eps[solid != 0] = 0.0
        cpu.set_psm(eps=eps, us=us)
        gpu.set_psm(eps=eps, us=us)
        cpu.step(1)
        gpu.step(1)
        worst = max(worst, _rel(cpu, gpu))
        B, _, force = gpu.psm_fields()
        sel = cpu.B > 0
        assert sel.sum() > 20 and np.array_equal(sel, B > 0)
        ref = cpu.force[:, sel]
        worst = max(worst, float(np.max(np.abs(force[:, sel] - ref)) / np.max(np.abs(ref))))
    return worst


def _coupled_pair(dtype, shape=(8, 8, 8), method="linear"):
    """The same three particles (two with overlapping node sets, one wrapping in y and z, one
    reaching a wall layer) in a box with solid layers at x = 0 and nx − 1, on both backends."""
    from solver.coupling.cuda_system import CudaCoupledSystem
    from solver.coupling.system import CoupledSystem
    from solver.coupling.units import LatticeUnits
    from solver.dem import DEM, DEMParams, Geometry, make_state
    from solver.lbm.cuda_fluid import CudaFluid
    from solver.lbm.fluid import Fluid
    R_lu, d = 1.8, 5e-6
    dx = d / (2 * R_lu)
    dt = (1.0 / 6.0) * dx * dx / 1e-6
    units = LatticeUnits(dx, dt, 1000.0)
    solid = np.zeros(shape, np.uint8)
    solid[0] = 1
    solid[-1] = 1
    pos = np.array([[2.5, 3.0, 3.0], [5.5, 4.5, 4.5], [4.0, 7.6, 0.3]]) * dx
    vel = np.array([[1e-3, 0.0, 4e-3], [-2e-3, 1e-3, 2e-3], [0.0, 0.0, 5e-3]])
    omega = np.array([[0.0, 2e4, 0.0], [1e4, 0.0, -1e4], [0.0, 0.0, 3e4]])
    out = []
    for Fl, Sys in ((Fluid, CoupledSystem), (CudaFluid, CudaCoupledSystem)):
        st = make_state(pos, d / 2, 3500.0, velocity=vel)
        st.omega[...] = omega
        fl = Fl(shape, 1.0, collision="bgk", body_force=(0.0, 0.0, 2e-6), solid=solid, dtype=dtype,
                psm=True)
        f = _perturbed(shape, dtype, 4, u_amp=0.005)
        if Fl is Fluid:
            for i in range(Q):
                fl.f[i][...] = f[i]
        else:
            fl.set_populations(f)
        dem = DEM(st, DEMParams(), Geometry(shape[0] * dx, shape[1] * dx, shape[2] * dx))
        out.append(Sys(fl, dem, units, o_x=0, n_sub=2, method=method, apply_torque=True))
    return out


def coupled_step(dtype, method="linear", steps=3):
    """Coupled steps on both backends: the largest relative difference of the hydrodynamic
    force and torque per particle (to the largest CPU value), of ε, and of the populations."""
    cpu, gpu = _coupled_pair(dtype, method=method)
    worst = 0.0
    for _ in range(steps):
        cpu.step(1)
        gpu.step(1)
        for a, b in ((cpu.hydro_force_si, gpu.hydro_force_si), (cpu.hydro_torque_si, gpu.hydro_torque_si)):
            assert np.abs(a).max() > 0
            worst = max(worst, float(np.abs(b - a).max() / np.abs(a).max()))
        worst = max(worst, float(np.abs(gpu.solid_fraction() - cpu.solid_fraction()).max()))
        worst = max(worst, _rel(cpu.fluid, gpu.fluid))
    assert gpu.bytes_to_device == 3 * 80 and gpu.bytes_to_host == 3 * 48
    return worst


CASES = {
    "fluid_bgk_f64": lambda: fluid_step(np.float64, "bgk"),
    "fluid_trt_f64": lambda: fluid_step(np.float64, "trt"),
    "fluid_trt_f32": lambda: fluid_step(np.float32, "trt"),
    "wall_f64": lambda: wall_step(np.float64),
    "wall_f32": lambda: wall_step(np.float32),
    "psm_f64": lambda: psm_step(np.float64),
    "psm_f32": lambda: psm_step(np.float32),
    "psm_superposition_f64": lambda: psm_step(np.float64, superposition=True),
    "coupled_f64": lambda: coupled_step(np.float64),
    "coupled_f32": lambda: coupled_step(np.float32, steps=2),
    "coupled_exact_f64": lambda: coupled_step(np.float64, method="exact", steps=1),
}


def main(names):
    out = {}
    for name in names:
        t0 = time.perf_counter()
        err = CASES[name]()
        out[name] = {"err": err, "seconds": time.perf_counter() - t0}
    print(json.dumps(out))


if __name__ == "__main__":
    main(sys.argv[1:] or list(CASES))
