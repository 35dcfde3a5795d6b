"""``clog bench lbm --backend cuda``: MLUPS of the CUDA backend's bare LBM step against the
device's own streaming bandwidth, measured by a copy kernel in the same run (docs/gpu.md).

One record per (domain, precision): ``domain`` (``box96``, ``box256``: periodic all-fluid
boxes; ``test_cell``: the paper's cell at d/δx 10, 21 × 150 × 200 nodes), ``precision``,
``mlups`` (fluid node updates per µs), ``roofline_mlups`` = copy bandwidth / (2 · 19 · bytes per
value) (in-place AA: each population read and written once per step), ``ratio_roofline``,
``bandwidth_gbs`` (copy kernel: 2 · bytes / time), ``device``, ``steps``, ``simulated``.
Timings: median of ``repeats`` timed runs after a warm-up (compilation); every timed run ends
with a device synchronisation.

Under numba-cuda's simulator (NUMBA_ENABLE_CUDASIM=1) only ``quick`` runs, on an 8³ box and a
small copy: it exercises the code, and its numbers are the simulator's, not a device's
(``simulated = true``).
"""
from __future__ import annotations

import time

import numpy as np
from numba import cuda

from solver import backend as _backend
from solver.lbm import geometry
from solver.lbm import cuda_kernels as _k
from solver.lbm.cuda_fluid import BLOCK, CudaFluid, _blocks
from solver.errors import ParameterError


def device_name() -> str:
    if _backend.simulated():
        return "numba-cuda simulator (CPU)"
    d = cuda.get_current_device()
    name = d.name.decode() if isinstance(d.name, bytes) else str(d.name)
    return f"{name} (cc {d.compute_capability[0]}.{d.compute_capability[1]})"


def _timed(fn, repeats):
    fn()
    cuda.synchronize()
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        cuda.synchronize()
        ts.append(time.perf_counter() - t0)
    return float(np.median(ts))


def copy_bandwidth(nbytes: int, repeats: int = 5) -> float:
    """Device streaming bandwidth (bytes/s) of the copy kernel on ``nbytes`` per array."""
    n = int(nbytes) // 4
    src = cuda.to_device(np.ones(n, np.float32))
    dst = cuda.device_array(n, np.float32)
    t = _timed(lambda: _k.copy[_blocks(n), BLOCK](dst, src), repeats)
    return 2 * n * 4 / t


def domains(quick: bool) -> dict:
    if _backend.simulated():
        return {"box8": ((8, 8, 8), None)}
    g = geometry.test_cell()
    out = {"box96": ((96, 96, 96), None), "test_cell": (g.shape, g.solid)}
    if not quick:
        out["box256"] = ((256, 256, 256), None)
    return out


def run_benchmark(quick: bool = False) -> list[dict]:
    _backend.require("cuda", "--backend")
    sim = _backend.simulated()
    if sim and not quick:
        raise ParameterError("--quick", "under the CUDA simulator only --quick runs (tiny sizes)")
    steps, repeats = (2, 1) if sim else ((20, 3) if quick else (100, 5))
    bw = copy_bandwidth(16 * 1024 if sim else (256 if quick else 1024) * 1024 ** 2, repeats)
    dev = device_name()
    out = []
    for name, (shape, solid) in domains(quick).items():
        for dt in (np.float32, np.float64):
            fl = CudaFluid(shape, 1.0, collision="bgk", body_force=1e-6, solid=solid, dtype=dt)
            fluid = int((fl.solid == 0).sum())
            t = _timed(lambda: fl.step(steps), repeats)
            mlups = fluid * steps / t / 1e6
            roof = bw / (2 * 19 * np.dtype(dt).itemsize) / 1e6
            out.append({"domain": name, "precision": np.dtype(dt).name, "mlups": mlups,
                        "roofline_mlups": roof, "ratio_roofline": mlups / roof,
                        "bandwidth_gbs": bw / 1e9, "nodes": int(np.prod(shape)),
                        "fluid_nodes": fluid, "steps": steps, "device": dev, "simulated": sim})
            del fl
    return out
