"""One DEM evaluation (SI): contact detection, then the per-interaction kernels of
:mod:`solver.dem.interactions` for what it found — Hertz/Coulomb contacts particle–particle,
particle–plane and particle–ridge-box (with tangential history), and DLVO: particle–particle
within the cutoff along the centre line, particle–wall from the recessed planes only, in x.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from .cells import find_pairs
from .detect import pair_overlap, ridge_distance
from .history import new_history, replace
from .interactions import dlvo_pair, dlvo_wall, hertz_pair, hertz_wall
from .kernel_args import Work, kernel
from .state import FIRST_BOX, LOWER_PLANE, UPPER_PLANE


@kernel
def _set(v, a, b, c):
    v[0] = a
    v[1] = b
    v[2] = c


@njit(cache=True)
def compute_forces(b, cell, law, el, dt):
    """Fill ``b.force``/``b.torque`` (N, N m) with all interaction forces and replace the history
    slots by the contacts of this evaluation (springs advanced by dt; dt = 0 evaluates only).

    ``b`` Particles, ``cell`` Cell, ``law`` ContactLaw, ``el`` DLVOLaw
    (:mod:`solver.dem.kernel_args`). DLVO kernels run only for a Hamaker constant > 0. Returns
    the number of contacts."""
    n = b.position.shape[0]
    use_p = el.a_pair > 0.0
    use_w = el.a_wall > 0.0
    b.force[:, :] = 0.0
    b.torque[:, :] = 0.0
    new = new_history(b.hist_partner, b.hist_xi)
    w = Work(np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3))
    nv = w.nv
    p = w.p
    pos = b.position
    radius = b.radius
    alive = b.alive
    h = cell.h
    x_hi = cell.x_hi
    cutoff = el.cutoff
    ncontact = 0
    extra = cutoff if use_p else 0.0
    pi, pj = find_pairs(pos, radius, alive, x_hi, h, cell.z_lo, cell.z_hi, extra)
    for q in range(pi.size):
        i = pi[q]
        j = pj[q]
        delta = pair_overlap(pos, radius, i, j, h, nv)
        if delta > 0.0:
            ncontact += 1
            hertz_pair(b, i, j, delta, nv, law, dt, new, w)
        elif use_p and -delta < cutoff:
            dlvo_pair(b, i, j, -delta, nv, el)
    boxes = cell.boxes
    for i in range(n):
        if not alive[i]:
            continue
        r = radius[i]
        # lower recessed plane x = 0
        gap = pos[i, 0] - r
        if gap < 0.0:
            ncontact += 1
            _set(nv, 1.0, 0.0, 0.0)
            hertz_wall(b, i, LOWER_PLANE, -gap, nv, law, dt, new, w)
        elif use_w and gap < cutoff:
            dlvo_wall(b, i, gap, False, el)
        # upper recessed plane x = x_hi
        gap = x_hi - pos[i, 0] - r
        if gap < 0.0:
            ncontact += 1
            _set(nv, -1.0, 0.0, 0.0)
            hertz_wall(b, i, UPPER_PLANE, -gap, nv, law, dt, new, w)
        elif use_w and gap < cutoff:
            dlvo_wall(b, i, gap, True, el)
        # ridge boxes (contact only; no electrostatics)
        for k in range(boxes.shape[0]):
            dist = ridge_distance(pos, i, r, boxes, k, h, p, nv)
            if dist < r:
                ncontact += 1
                hertz_wall(b, i, FIRST_BOX - k, r - dist, nv, law, dt, new, w)
    replace(b.hist_partner, b.hist_xi, new)
    return ncontact
