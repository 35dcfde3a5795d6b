"""Wall objects of the test cell (SI): the recessed planes x = 0 (normal +x) and x = x_hi
(normal −x), and axis-aligned ridge boxes given as an (n, 2, 3) array of [lo, hi] corners, with
the closest point on a box found by clamping (periodic images in y of period h).
Wall electrostatics act from the recessed planes only, in x (see :mod:`solver.dem.integrate`).
"""
from __future__ import annotations

import math

import numpy as np

from solver.errors import ParameterError
from .kernel_args import kernel


def check_boxes(boxes) -> np.ndarray:
    """Validate ridge boxes: (n, 2, 3) float64 [lo, hi] corners with lo < hi (m)."""
    b = np.asarray(boxes if boxes is not None else np.zeros((0, 2, 3)), dtype=np.float64)
    if b.size == 0:
        return np.zeros((0, 2, 3))
    if b.ndim != 3 or b.shape[1:] != (2, 3):
        raise ParameterError("ridges", f"boxes must have shape (n, 2, 3), got {b.shape}")
    if not np.all(b[:, 0] < b[:, 1]):
        raise ParameterError("ridges", "every box needs lo < hi on all three axes")
    return np.ascontiguousarray(b)


@kernel
def box_normal(p, lo, hi, h, out_n):
    """Signed distance (m) from point p to box [lo, hi] and the unit outward normal toward p.

    The box is taken with its nearest periodic image in y (period h; h <= 0 disables). For p
    outside, the distance is |p − c| (c the clamped closest point) and n = (p − c)/|p − c|; for p
    inside, the distance is minus the depth below the nearest face and n that face's normal.
    """
    best = 1e300
    for s in range(-1, 2):
        if h <= 0.0 and s != 0:
            continue
        sh = s * h
        d2 = 0.0
        inside = True
        tmp0 = 0.0
        tmp1 = 0.0
        tmp2 = 0.0
        for k in range(3):
            q = p[k] - (sh if k == 1 else 0.0)
            c = min(max(q, lo[k]), hi[k])
            if c != q:
                inside = False
            dk = q - c
            d2 += dk * dk
            if k == 0:
                tmp0 = dk
            elif k == 1:
                tmp1 = dk
            else:
                tmp2 = dk
        if inside:
            # depth to nearest face
            dmin = 1e300
            kk = 0
            sg = 1.0
            for k in range(3):
                q = p[k] - (sh if k == 1 else 0.0)
                a = q - lo[k]
                b = hi[k] - q
                if a < dmin:
                    dmin = a
                    kk = k
                    sg = -1.0
                if b < dmin:
                    dmin = b
                    kk = k
                    sg = 1.0
            if -dmin < best:
                best = -dmin
                out_n[0] = 0.0
                out_n[1] = 0.0
                out_n[2] = 0.0
                out_n[kk] = sg
        else:
            dist = math.sqrt(d2)
            if dist < best:
                best = dist
                out_n[0] = tmp0 / dist
                out_n[1] = tmp1 / dist
                out_n[2] = tmp2 / dist
    return best
