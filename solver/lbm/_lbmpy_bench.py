"""lbmpy comparison for :mod:`solver.lbm.bench` (optional dependency, ``pip install .[bench]``).

D3Q19 SRT (ω = 1) with Guo forcing along z, in-place AA streaming (even/odd kernels), global CSE,
OpenMP over the available Numba thread count, vectorised for the host CPU where pystencils can,
and lbmpy's own periodicity handling each step (ghost layers). Importing this module raises
ImportError when lbmpy is absent.
"""
from __future__ import annotations

import time

import numpy as np
import numba

import pystencils as ps  # noqa: F401  (ImportError when absent)
from lbmpy import LBMConfig, LBMOptimisation, LBStencil, Method, Stencil, ForceModel
from lbmpy.creationfunctions import create_lb_function
from lbmpy.advanced_streaming import LBMPeriodicityHandling, Timestep

_CACHE = {}


def _kernels(shape, dtype, psm=None):
    """lbmpy's even/odd AA kernels for ``shape`` (cached); ``psm`` = (B, u_s (3, ...)): with its
    PSM (``PSMConfig``, NEBB solid collision, Noble & Torczynski's, as this solver's) on those
    fields."""
    key = (tuple(shape), np.dtype(dtype).name, psm is not None)
    if key in _CACHE:
        return _CACHE[key]
    nthreads = numba.get_num_threads()
    dh = ps.create_data_handling(domain_size=tuple(shape), periodicity=(True, True, True),
                                 default_target=ps.Target.CPU)
    stencil = LBStencil(Stencil.D3Q19)
    pdfs = dh.add_array("pdfs", values_per_cell=19, dtype=np.dtype(dtype).name)
    w = np.array([1 / 3] + [1 / 18] * 6 + [1 / 36] * 12)
    dh.cpu_arrays["pdfs"][...] = w.astype(dtype)
    psm_cfg = None
    if psm is not None:
        from lbmpy.partially_saturated_cells import PSMConfig
        fB = dh.add_array("B", values_per_cell=1, dtype=np.dtype(dtype).name)
        fus = dh.add_array("us", values_per_cell=3, dtype=np.dtype(dtype).name)
        dh.cpu_arrays["B"][1:-1, 1:-1, 1:-1] = psm[0]
        dh.cpu_arrays["us"][1:-1, 1:-1, 1:-1] = np.moveaxis(psm[1], 0, -1)
        psm_cfg = PSMConfig(fraction_field=fB, object_velocity_field=fus, solid_collision=1)
    kernels = {}
    desc = None
    for ts in (Timestep.EVEN, Timestep.ODD):
        cfg_lbm = LBMConfig(stencil=stencil, method=Method.SRT, relaxation_rate=1.0,
                            force_model=ForceModel.GUO, force=(0.0, 0.0, 1e-6),
                            streaming_pattern="aa", timestep=ts, compressible=True,
                            psm_config=psm_cfg)
        opt = LBMOptimisation(symbolic_field=pdfs, cse_global=True)
        last = None
        for target, vec in ((ps.Target.CurrentCPU, True), (ps.Target.CPU, False)):
            try:
                cfg = ps.CreateKernelConfig(target=target)
                cfg.cpu.openmp.enable = True
                cfg.cpu.openmp.num_threads = nthreads
                if vec:
                    cfg.cpu.vectorize.enable = True
                    cfg.cpu.vectorize.assume_inner_stride_one = True
                kernels[ts] = create_lb_function(lbm_config=cfg_lbm, lbm_optimisation=opt, config=cfg)
                desc = (f"{target.name}, vectorize={vec}, openmp={nthreads}, cse_global, aa, SRT+Guo"
                        + (", PSM (NEBB)" if psm is not None else ""))
                break
            except Exception as exc:  # try the next, plainer configuration
                last = exc
        if ts not in kernels:
            raise last
    periodic = LBMPeriodicityHandling(stencil, dh, "pdfs", streaming_pattern="aa")
    _CACHE[key] = (dh, kernels, periodic, desc)
    return _CACHE[key]


def mlups(shape, dtype, steps, repeats, psm=None):
    """(median MLUPS over ``repeats`` runs of ``steps`` steps, configuration string); ``psm`` as
    :func:`_kernels`'s."""
    dh, kernels, periodic, desc = _kernels(shape, dtype, psm)
    order = (Timestep.EVEN, Timestep.ODD)

    def run(n):
        for s in range(n):
            ts = order[s % 2]
            periodic(ts)
            dh.run_kernel(kernels[ts])

    run(2)
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        run(steps)
        ts.append(time.perf_counter() - t0)
    return int(np.prod(shape)) * steps / float(np.median(ts)) / 1e6, desc
