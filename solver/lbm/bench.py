"""Benchmarks of the LBM kernel against the memory-bandwidth roofline and lbmpy, same run.

:func:`run_benchmark` returns one record per (domain, precision) with the keys
``domain, precision, mlups, roofline_mlups, ratio_roofline, lbmpy_mlups, ratio_lbmpy`` plus
extra keys (``nodes``, ``fluid_nodes``, ``bandwidth_gbs``, ``roofline_bytes``, ``threads``,
``steps``, ``lbmpy_config``), and one extra record with ``domain = "test_cell_psm0.2"`` that
measures the PSM node update at solid fraction 0.2 (extra keys ``mlups_no_psm``,
``psm_overhead`` = t_psm/t_plain − 1, ``solid_fraction``, ``n_spheres``; the peer: lbmpy's
PSM kernel (``PSMConfig``, NEBB) on the same B and u_s, ``lbmpy_mlups`` and its own
``lbmpy_psm_overhead`` against its plain kernel in the same run, ``ratio_lbmpy`` as in the
other records: this solver's fluid-node MLUPS / lbmpy's, whose box of the same dimensions is all
fluid).

* MLUPS = fluid node updates per µs (wall solid nodes do no work and move no data; lbmpy's box
  is all fluid, so its MLUPS counts every node of the same dimensions).
* Roofline: an in-place read+write Numba sweep (``a[i] = a[i]*s + t``, parallel) over an array of
  at least 4× the L3 size in sysfs (≥ 256 MiB, ≤ 2 GiB): bandwidth = 2·bytes/time; roofline MLUPS
  = bandwidth / (2 · 19 · bytes per value) (in-place AA traffic, no write-allocate).
* lbmpy (optional, ``pip install .[bench]``): D3Q19 SRT with Guo forcing, AA streaming,
  vectorised where available, CSE, OpenMP, its periodicity handling each step.
Timings: median of ``repeats`` runs; the first run (compilation) is discarded.
"""
from __future__ import annotations

import os
import time

import numpy as np
import numba
from numba import njit, prange

from solver.lbm.fluid import Fluid
from solver.lbm import geometry
from solver.lbm.psm import add_sphere_fraction, b_from_eps, weighting_code

KEYS = ("domain", "precision", "mlups", "roofline_mlups", "ratio_roofline", "lbmpy_mlups",
        "ratio_lbmpy")


@njit(cache=True, parallel=True)
def _sweep(a, s, t):
    for i in prange(a.size):
        a[i] = a[i] * s + t


def _l3_bytes() -> int:
    try:
        with open("/sys/devices/system/cpu/cpu0/cache/index3/size") as fh:
            txt = fh.read().strip()
        mult = {"K": 1024, "M": 1024 ** 2, "G": 1024 ** 3}.get(txt[-1], 1)
        return int(txt.rstrip("KMG")) * mult
    except OSError:
        return 32 * 1024 ** 2


def roofline(dtype, quick=False, repeats=5):
    """In-place read+write bandwidth (bytes/s) and the array size used."""
    nbytes = min(max(4 * _l3_bytes(), 256 * 1024 ** 2), (512 if quick else 2048) * 1024 ** 2)
    a = np.ones(nbytes // np.dtype(dtype).itemsize, dtype=dtype)
    s, t = dtype(1.0), dtype(0.0)
    _sweep(a, s, t)
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        _sweep(a, s, t)
        ts.append(time.perf_counter() - t0)
    return 2 * a.nbytes / float(np.median(ts)), a.nbytes


def _time_fluid(fl, steps, repeats):
    fl.step(2)  # compile / warm
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fl.step(steps)
        ts.append(time.perf_counter() - t0)
    return float(np.median(ts))


def _time_interleaved(fluids, steps, repeats):
    """Median seconds per ``steps`` steps of each fluid, runs alternated (A B B A ...) so that a
    change in machine load hits both alike."""
    for fl in fluids:
        fl.step(2)
    ts = [[] for _ in fluids]
    order = list(range(len(fluids)))
    for r in range(repeats):
        for i in (order if r % 2 == 0 else order[::-1]):
            t0 = time.perf_counter()
            fluids[i].step(steps)
            ts[i].append(time.perf_counter() - t0)
    return tuple(float(np.median(t)) for t in ts)


def _domains():
    g = geometry.test_cell()
    return {"test_cell": (g.shape, g.solid), "box96": ((96, 96, 96), None)}


def _pack_spheres(g, radius, target, rng, tau):
    """Random non-overlapping spheres in the channel until Σε ≥ target × fluid volume."""
    eps = np.zeros(g.shape)
    us = np.zeros((3,) + g.shape)
    cen = []
    fluid_vol = g.fluid_nodes
    xlo, xhi = g.a_lu + radius, g.w_lu - radius
    tries = 0
    while eps.sum() < target * fluid_vol and tries < 200000:
        tries += 1
        p = np.array([rng.uniform(xlo, xhi), rng.uniform(0, g.ny), rng.uniform(0, g.nz)])
        ok = True
        for q in cen:
            d = p - q
            d[1] -= g.ny * round(d[1] / g.ny)
            d[2] -= g.nz * round(d[2] / g.nz)
            if d @ d < (2 * radius) ** 2:
                ok = False
                break
        if ok:
            cen.append(p)
            add_sphere_fraction(eps, us, p, radius, np.array([1e-3, 0.0, 2e-3]), float(g.origin_x),
                                False, 0)
    return eps, us, len(cen)


def _lbmpy_mlups(shape, dtype, steps, repeats, psm=None):
    """lbmpy's D3Q19 SRT + Guo, AA pattern, vectorised, CSE, OpenMP; periodic; ``psm`` = (B, u_s):
    with its PSM on those fields. None if absent."""
    try:
        from solver.lbm import _lbmpy_bench
    except ImportError:
        return None, None
    try:
        return _lbmpy_bench.mlups(shape, dtype, steps, repeats, psm)
    except Exception as exc:  # lbmpy present but failed: report why
        return None, f"failed: {type(exc).__name__}: {exc}"[:200]


def run_benchmark(quick: bool = False, threads: int | None = None) -> list[dict]:
    """MLUPS of the fused kernel for f64/f32 on the test cell and a 96³ periodic box.

    Returns records with :data:`KEYS` (lbmpy entries None when lbmpy is absent) plus extras, and
    one PSM-overhead record (see module docstring). ``threads`` sets Numba's thread count.
    """
    if threads is not None:
        numba.set_num_threads(int(threads))
    nthreads = numba.get_num_threads()
    repeats = 3 if quick else 5
    out = []
    roof = {}
    for dt in (np.float64, np.float32):
        roof[dt] = roofline(dt, quick=quick)
    for name, (shape, solid) in _domains().items():
        for dt in (np.float64, np.float32):
            fl = Fluid(shape, 1.0, collision="bgk", body_force=1e-6, solid=solid, dtype=dt)
            nodes = int(np.prod(shape))
            fluid = int((fl.solid == 0).sum())
            steps = 10 if quick else 40
            t = _time_fluid(fl, steps, repeats)
            mlups = fluid * steps / t / 1e6
            bw, nb = roof[dt]
            item = np.dtype(dt).itemsize
            rmlups = bw / (2 * 19 * item) / 1e6
            lb, cfg = _lbmpy_mlups(shape, dt, steps, repeats)
            out.append({"domain": name, "precision": np.dtype(dt).name, "mlups": mlups,
                        "roofline_mlups": rmlups, "ratio_roofline": mlups / rmlups,
                        "lbmpy_mlups": lb, "ratio_lbmpy": (mlups / lb) if lb else None,
                        "nodes": nodes, "fluid_nodes": fluid, "bandwidth_gbs": bw / 1e9,
                        "roofline_bytes": nb, "threads": nthreads, "steps": steps,
                        "lbmpy_config": cfg})
            del fl
    # PSM overhead at solid fraction 0.2 on the test cell (f64)
    g = geometry.test_cell()
    rng = np.random.default_rng(1)
    eps, us, nsph = _pack_spheres(g, 5.0, 0.2, rng, 1.0)
    for dt in (np.float64,):
        plain = Fluid(g.shape, 1.0, collision="bgk", body_force=1e-6, solid=g.solid, dtype=dt, psm=True)
        fl = Fluid(g.shape, 1.0, collision="bgk", body_force=1e-6, solid=g.solid, dtype=dt, psm=True)
        fl.set_psm(eps=eps, us=us)
        steps = 10 if quick else 40
        t_plain, t_psm = _time_interleaved((plain, fl), steps, repeats)
        fluid = g.fluid_nodes
        mlups = fluid * steps / t_psm / 1e6
        bw, nb = roof[dt]
        rmlups = bw / (2 * 19 * np.dtype(dt).itemsize) / 1e6
        # the peer: lbmpy's PSM kernel on the same B and u_s against its plain kernel, same run
        Bf = np.zeros(g.shape)
        b_from_eps(eps, 1.0, Bf, weighting_code("B2"))
        lb_psm, cfg = _lbmpy_mlups(g.shape, dt, steps, repeats, psm=(Bf, us))
        lb_plain, _ = _lbmpy_mlups(g.shape, dt, steps, repeats)
        out.append({"domain": "test_cell_psm0.2", "precision": np.dtype(dt).name, "mlups": mlups,
                    "roofline_mlups": rmlups, "ratio_roofline": mlups / rmlups,
                    "lbmpy_mlups": lb_psm, "ratio_lbmpy": (mlups / lb_psm) if lb_psm else None,
                    "lbmpy_mlups_no_psm": lb_plain,
                    "lbmpy_psm_overhead": (lb_plain / lb_psm - 1.0) if lb_psm and lb_plain else None,
                    "lbmpy_config": cfg,
                    "mlups_no_psm": fluid * steps / t_plain / 1e6,
                    "psm_overhead": t_psm / t_plain - 1.0,
                    "solid_fraction": float(eps.sum() / fluid), "n_spheres": nsph,
                    "psm_nodes": int((eps > 0).sum()), "threads": nthreads, "steps": steps})
    return out


if __name__ == "__main__":  # pragma: no cover
    import json
    import sys
    print(json.dumps(run_benchmark(quick="--quick" in sys.argv), indent=1))
