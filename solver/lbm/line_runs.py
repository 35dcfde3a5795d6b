"""PSM line runs: which lattice lines (x, y) hold wall or PSM nodes, and each such line split into
runs of fluid, PSM and solid nodes along z, so the fused step updates fluid runs with the fluid
kernel and PSM runs with the PSM node (the line-flag bits of :mod:`solver.lbm.flags`). Used by
:class:`solver.lbm.fluid.Fluid`; moved out of fluid.py unchanged."""
from __future__ import annotations

from numba import njit, prange

from solver.lbm.flags import WALL, NEAR_WALL, PSM, ALL_SOLID

MAX_RUNS = 64
#: PSM runs are padded to a multiple of this many nodes (the f64 vector width of the z loops)
PAD = 4


@njit(cache=True, parallel=True)
def _line_runs(solid, B, flags, runs, nruns, merge_gap=0):
    """Split each line with wall solid or PSM nodes (WALL or PSM, not ALL_SOLID) into runs of B == 0 /
    B > 0 fluid nodes, wall solid nodes left out (see kernels docstring). One pass per line with
    a node code 0 fluid / 1 PSM / 2 solid (a run ends where the code changes)."""
    nx, ny, nz = B.shape
    maxr = runs.shape[1]
    for line in prange(nx * ny):
        x = line // ny
        y = line - x * ny
        fl = flags[line]
        if (fl & (WALL | PSM)) == 0 or (fl & ALL_SOLID) != 0:
            nruns[line] = -1
            continue
        r = 0
        prev = 2
        for k in range(nz):
            c = 2 if solid[x, y, k] else (1 if B[x, y, k] > 0.0 else 0)
            if c != prev:
                if prev != 2:
                    runs[line, r - 1, 1] = k
                if c != 2:
                    if r >= maxr:
                        r = -1
                        break
                    runs[line, r, 0] = k
                    runs[line, r, 2] = c
                    r += 1
                prev = c
        if r > 0 and prev != 2:
            runs[line, r - 1, 1] = nz
        nruns[line] = _pad_psm_runs(runs, line, r, merge_gap) if r > 0 else r


@njit(cache=True)
def _pad_psm_runs(runs, line, r, merge_gap):
    """Lengthen each PSM run to a multiple of PAD nodes with the B = 0 nodes after it (merging a
    PSM run reached through a swallowed fluid run); returns the new run count. The vectorised PSM
    loop then has no scalar remainder (PSM runs are short, ≈ 8 nodes at φ̄ 0.2); a B = 0 node
    through the PSM update gets the fluid result (B = 0 exactly) and a zero force in ``fout``.
    ``merge_gap`` > 0: a fluid run of at most that many nodes between two PSM runs is taken into
    them as well (one run instead of three: fewer, longer loops for the fragmented lines of a
    dense suspension, at the PSM update's price for those fluid nodes)."""
    w = 0
    i = 0
    while i < r:
        k0 = runs[line, i, 0]
        k1 = runs[line, i, 1]
        kind = runs[line, i, 2]
        i += 1
        if kind == 1:
            while True:
                if (merge_gap > 0 and i + 1 < r and runs[line, i, 0] == k1
                        and runs[line, i, 2] == 0
                        and runs[line, i, 1] - runs[line, i, 0] <= merge_gap
                        and runs[line, i + 1, 0] == runs[line, i, 1]
                        and runs[line, i + 1, 2] == 1):
                    k1 = runs[line, i + 1, 1]
                    i += 2
                    continue
                pad = (PAD - (k1 - k0) % PAD) % PAD
                if pad == 0 or i >= r or runs[line, i, 0] != k1 or runs[line, i, 2] != 0:
                    break
                n0 = runs[line, i, 0]
                n1 = runs[line, i, 1]
                take = min(pad, n1 - n0)
                k1 += take
                if take < n1 - n0:
                    runs[line, i, 0] = n0 + take
                    break
                i += 1
                if i < r and runs[line, i, 0] == k1 and runs[line, i, 2] == 1:
                    k1 = runs[line, i, 1]
                    i += 1
        runs[line, w, 0] = k0
        runs[line, w, 1] = k1
        runs[line, w, 2] = kind
        w += 1
    return w


@njit(cache=True)
def _mark_psm_lines(flags, prev, cand, out):
    """Drop the PSM bit on the lines ``prev``, then set it on each line of ``cand`` (repeats
    allowed), listing each marked line once in ``out`` (the bit is the visited mark: no other
    line has it after the first loop). Returns the count."""
    for q in range(prev.shape[0]):
        flags[prev[q]] &= ~PSM
    n = 0
    for q in range(cand.shape[0]):
        line = cand[q]
        if (flags[line] & PSM) == 0:
            flags[line] |= PSM
            out[n] = line
            n += 1
    return n


@njit(cache=True, parallel=True)
def _line_flags(solid, B, flags):
    nx, ny, nz = solid.shape
    for line in prange(nx * ny):
        x = line // ny
        y = line - x * ny
        fl = 0
        nsol = 0
        for k in range(nz):
            if solid[x, y, k]:
                nsol += 1
        if nsol > 0:
            fl |= WALL | NEAR_WALL
        if nsol == nz:
            fl |= ALL_SOLID
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                xx = (x + dx) % nx
                yy = (y + dy) % ny
                for k in range(nz):
                    if solid[xx, yy, k]:
                        fl |= NEAR_WALL
                        break
        for k in range(nz):
            if B[x, y, k] > 0.0 and not solid[x, y, k]:
                fl |= PSM
                break
        flags[line] = fl
