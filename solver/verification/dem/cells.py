"""The cell-list neighbour search against the O(n²) brute force on random packings."""
from __future__ import annotations

import numpy as np

from solver.dem.cells import find_pairs, find_pairs_brute
from solver.dem.sphere import sphere_volume
from ..registry import register
from .common import D, Record


# ----------------------------------------------------------------------------------------------
# 6. Cell lists vs brute force
# ----------------------------------------------------------------------------------------------


def random_packing(n, phi=0.45, d=D, seed=0, aspect=(2.0, 15.0, 20.0), polydisperse=0.0):
    """Random (overlapping allowed) positions of n spheres at nominal solid fraction phi in a box
    (x_hi, h, l) of the given aspect; returns (pos, radius, x_hi, h, l). Dense on purpose."""
    rng = np.random.default_rng(seed)
    r = 0.5 * d * (1 + polydisperse * (rng.random(n) - 0.5))
    vol = np.sum(sphere_volume(r)) / phi
    s = (vol / np.prod(aspect)) ** (1 / 3)
    x_hi, h, l = (a * s for a in aspect)
    pos = rng.random((n, 3)) * np.array([x_hi, h, l])
    return pos, r, x_hi, h, l


@register("dem", quick=True)
def cells_vs_brute(ns=(50, 400, 2000), seeds=(0, 1, 2), extra=100e-9) -> Record:
    """Cell lists give exactly the brute-force pair set (with periodic y) on dense random
    packings (φ = 0.45 nominal, mono- and polydisperse, with and without the DLVO range).
    value = number of mismatching pairs summed over all packings (reference 0, exact)."""
    mism = 0
    total = 0
    for n in ns:
        for seed in seeds:
            for poly in (0.0, 0.4):
                for ex in (0.0, extra):
                    pos, r, x_hi, h, l = random_packing(n, seed=seed, polydisperse=poly)
                    alive = np.ones(n, np.uint8)
                    a = set(zip(*find_pairs(pos, r, alive, x_hi, h, 0.0, l, ex)))
                    b = set(zip(*find_pairs_brute(pos, r, alive, h, ex)))
                    mism += len(a ^ b)
                    total += len(b)
    return Record("cells_vs_brute", "dem", float(mism), 0.0, 0.0, "pairs", mism == 0,
                  {"pairs_checked": total})
