"""Narrow-phase contact detection (SI): the overlap and unit normal of a candidate pair from the
cell lists (:func:`solver.dem.cells.find_pairs`), and the distance from a particle to a ridge box.
The recessed planes need no search: the gaps are x − R and x_hi − x − R."""
from __future__ import annotations

import math


from .kernel_args import kernel
from .walls import box_normal


@kernel
def pair_overlap(pos, radius, i, j, h, nv):
    """Overlap δ = R_i + R_j − |x_i − x_j| (m; minimum image in y, period h) of particles i, j
    (negative: the surface gap), with the unit normal from j to i written to ``nv``."""
    dx = pos[i, 0] - pos[j, 0]
    dy = pos[i, 1] - pos[j, 1]
    dy -= h * math.floor(dy / h + 0.5)
    dz = pos[i, 2] - pos[j, 2]
    dist = math.sqrt(dx * dx + dy * dy + dz * dz)
    delta = radius[i] + radius[j] - dist
    nv[0] = dx / dist
    nv[1] = dy / dist
    nv[2] = dz / dist
    return delta


@kernel
def ridge_distance(pos, i, r, boxes, k, h, p, nv):
    """Distance (m) from particle i (radius r) to ridge box k of ``boxes``, normal toward it in
    ``nv`` (see :func:`solver.dem.walls.box_normal`); ``inf`` without computing it when the gap
    along x or z (the non-periodic axes) is already ≥ r. ``p`` is (3,) scratch."""
    gx = max(boxes[k, 0, 0] - pos[i, 0], pos[i, 0] - boxes[k, 1, 0])
    gz = max(boxes[k, 0, 2] - pos[i, 2], pos[i, 2] - boxes[k, 1, 2])
    if gx >= r or gz >= r:
        return math.inf
    p[0] = pos[i, 0]
    p[1] = pos[i, 1]
    p[2] = pos[i, 2]
    return box_normal(p, boxes[k, 0], boxes[k, 1], h, nv)
