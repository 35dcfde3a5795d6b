"""The test cell in plan (z–y) and side (z–x) view with its particles: one drawing for every
figure of a deposit (the sharing-rule page's, the trial snapshots').

``cell`` is in units of d: ``l_d`` (streamwise period), ``h_d`` (spanwise period), ``x_hi_d``
(the upper recessed wall plane; the lower is x = 0) and ``ridges_d`` (boxes xlo, xhi, ylo, yhi,
zlo, zhi). Each particle is a circle of diameter d at its centre.
"""
from __future__ import annotations

import numpy as np


def draw_cell_views(top, side, cell: dict, x, y, z, *, values=None, cmap=None, norm=None,
                    colors=None, edges=None):
    """Draw the particles at (x, y, z) (in d) and the ridges on the plan view ``top`` and the
    side view ``side``: coloured by ``values`` through ``cmap``/``norm``, or by ``colors``; edged
    by ``edges`` (colours, or None). Returns the plan view's PatchCollection (for a colorbar)."""
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Circle, Rectangle
    L, h, x_hi = cell["l_d"], cell["h_d"], cell["x_hi_d"]
    pcs = []
    for ax, u, lo, hi in ((top, np.asarray(y), 0.0, h), (side, np.asarray(x), 0.0, x_hi)):
        for b in cell["ridges_d"]:
            if ax is top and b[0] < 0.5:          # plan view: one band per ridge pair
                ax.add_patch(Rectangle((b[4], 0.0), b[5] - b[4], h, color="0.88", zorder=0))
            elif ax is side:
                ax.add_patch(Rectangle((b[4], b[0]), b[5] - b[4], b[1] - b[0], color="0.55", zorder=0))
        pc = PatchCollection([Circle((zz, uu), 0.5) for zz, uu in zip(np.asarray(z), u)],
                             cmap=cmap, norm=norm, linewidths=0.8,
                             facecolors=colors if values is None else None,
                             edgecolors=edges if edges is not None else "none")
        if values is not None:
            pc.set_array(np.asarray(values))
        ax.add_collection(pc)
        pcs.append(pc)
        pad = 0.6 if ax is side else 0.0
        ax.set_xlim(0.0, L)
        ax.set_ylim(lo - pad, hi + pad)
        ax.set_aspect("equal")
        if ax is side:
            for wall in (lo, hi):
                ax.axhline(wall, color="0.3", lw=1.0)
    return pcs[0]
