"""Benchmark of the DEM contact search: cell-list cost vs particle count (and the O(n²) brute
force as the in-process baseline). Pure computation; the CLI (`clog bench dem`) prints it."""
from __future__ import annotations

import time

import numpy as np

from .cells import find_pairs, find_pairs_brute
from .sphere import sphere_volume


def _packing(n, phi, d, seed):
    rng = np.random.default_rng(seed)
    r = np.full(n, 0.5 * d)
    vol = sphere_volume(0.5 * d, n) / phi
    s = (vol / (2.0 * 15.0 * 20.0)) ** (1 / 3)  # test-cell aspect x:y:z = 2:15:20
    box = np.array([2.0 * s, 15.0 * s, 20.0 * s])
    return rng.random((n, 3)) * box, r, box


def _time(fn, repeats):
    fn()  # compile / warm
    best = np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(repeats):
            fn()
        best = min(best, (time.perf_counter() - t0) / repeats)
    return best


def run_benchmark(quick: bool = False, phi: float = 0.36, d: float = 5e-6, extra: float = 100e-9,
                  seed: int = 0) -> list[dict]:
    """Contact-search cost vs particle count n on random packings at solid fraction ``phi``
    (periodic y, DLVO range ``extra``). Each row: n, pairs, t_cell_s (per search), t_cell_per_
    particle_s, t_brute_s (O(n²) reference, only up to 4000 particles), brute/cell ratio."""
    ns = (250, 1000, 4000) if quick else (250, 500, 1000, 2000, 4000, 8000, 16000, 32000)
    rows = []
    for n in ns:
        pos, r, box = _packing(n, phi, d, seed)
        alive = np.ones(n, np.uint8)
        rep = max(1, int(20000 / n))
        pairs = find_pairs(pos, r, alive, box[0], box[1], 0.0, box[2], extra)[0].size
        tc = _time(lambda: find_pairs(pos, r, alive, box[0], box[1], 0.0, box[2], extra), rep)
        tb = (_time(lambda: find_pairs_brute(pos, r, alive, box[1], extra), max(1, rep // 10))
              if n <= 4000 else float("nan"))
        rows.append({"n": n, "pairs": int(pairs), "t_cell_s": tc, "t_cell_per_particle_s": tc / n,
                     "t_brute_s": tb, "brute_over_cell": tb / tc})
    return rows
