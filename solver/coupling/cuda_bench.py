"""``clog bench trial --backend cuda``: the coupled step on the CUDA backend against its bare LBM
step, in the same run, and what a trial costs on the device (docs/gpu.md).

Per precision (f32, f64), on the paper's scene (w/d 1.8, St 0.1, h/d 15, l/d 20, d/δx 10;
``quick``: d/δx 6, h/d 6, l/d 8) filled over its length at φ̄ 0.2 by the trial's own insertion
(:func:`solver.coupling.bench._fill`):

* ``coupled_ms`` (whole coupled step: mapping and gather kernels, the LBM, the host DEM, the
  particle transfers; ends synchronised by the force copy), ``bare_ms`` (the same lattice's LBM
  step, no particles), ``ratio_coupled_over_bare`` = bare_ms / coupled_ms (the coupled rate as a
  fraction of the bare one), ``coupled_mlups``, ``bare_mlups``;
* ``bytes_per_step`` host ↔ device (80 B per particle to the device, 48 B back), ``n_particles``;
* ``device_bytes_per_trial`` (populations, PSM fields, coupling workspace, wall mask) and
  ``trials_per_device`` = how many such trials fit in 90 % of the device's free memory at once
  (one process per trial, each within that budget; not run concurrently here, so their
  throughput together is not measured);
* ``paper_trial_hours``: the nominal LBM steps of the reference trial (D̄ 200) × coupled_ms
  (``quick``: scaled by the node ratio), and ``trials_per_hour`` = 1 / that (one trial at a time).

Under the simulator only ``quick`` runs, on a d/δx 4, h/d 2, l/d 4 cell for 2 steps: it exercises
the code; its numbers are the simulator's (``simulated = true``).
"""
from __future__ import annotations

import time

import numpy as np
from numba import cuda

from solver import backend as _backend
from solver.coupling.bench import _fill
from solver.errors import ParameterError
from solver.lbm.cuda_bench import device_name
from solver.lbm.cuda_fluid import CudaFluid, device_bytes
from solver.trial.run import Scene, Trial

PAPER = dict(w_d=1.8, St=0.1, phi=0.2)
QUICK = dict(resolution=6, h_d=6.0, l_d=8.0, ridge_count=2, fidelity="custom")
SIM = dict(resolution=4, h_d=2.0, l_d=4.0, ridge_count=1, fidelity="custom")


def _ms(fn, steps, repeats):
    fn(1)
    cuda.synchronize()
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn(steps)
        cuda.synchronize()
        ts.append((time.perf_counter() - t0) / steps * 1e3)
    return float(np.median(ts))


def run_benchmark(quick: bool = False) -> list[dict]:
    _backend.require("cuda", "--backend")
    sim = _backend.simulated()
    if sim and not quick:
        raise ParameterError("--quick", "under the CUDA simulator only --quick runs (tiny sizes)")
    steps, repeats = (2, 1) if sim else ((20, 3) if quick else (100, 3))
    extra = SIM if sim else (QUICK if quick else {})
    dev = device_name()
    free = None if sim else cuda.current_context().get_memory_info()[0]
    out = []
    for prec in ("f32", "f64"):
        kw = dict(PAPER, precision=prec, backend="cuda", **extra)
        scene = Scene(**kw)
        trial = Trial(scene, 1)
        n = _fill(trial, scene.phi)
        sysm = trial.system
        coupled = _ms(sysm.step, steps, repeats)
        bare = CudaFluid(trial.cell.shape, scene.tau, collision=scene.collision,
                         body_force=sysm.fluid.body_force, solid=trial.cell.solid,
                         dtype=sysm.fluid.dtype)
        bare_ms = _ms(bare.step, steps, repeats)
        fluid = int(trial.cell.fluid_nodes)
        budget = device_bytes(trial.cell.shape, sysm.fluid.dtype)
        ref_steps = float(Scene(**dict(PAPER, precision=prec, fidelity="custom")).derived["lbm_steps_estimate"])
        ref_nodes = float(Scene(**dict(PAPER, fidelity="custom")).derived["fluid_nodes"])
        hours = ref_steps * coupled * 1e-3 * (ref_nodes / fluid if extra else 1.0) / 3600.0
        out.append({"precision": prec, "phi": scene.phi, "n_particles": n, "coupled_ms": coupled,
                    "bare_ms": bare_ms, "ratio_coupled_over_bare": bare_ms / coupled,
                    "coupled_mlups": fluid / coupled / 1e3, "bare_mlups": fluid / bare_ms / 1e3,
                    "bytes_per_step": sysm.bytes_to_device + sysm.bytes_to_host,
                    "device_bytes_per_trial": budget,
                    "trials_per_device": None if free is None else int(0.9 * free // budget),
                    "paper_trial_hours": hours, "trials_per_hour": 1.0 / hours if hours > 0 else None,
                    "nodes": int(np.prod(trial.cell.shape)), "steps": steps, "device": dev,
                    "simulated": sim})
        del trial, sysm, bare
    return out
