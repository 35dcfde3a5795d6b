"""Per-(x, y)-line flag bits of the LBM kernels (``Fluid.flags[x*ny + y]``).

A line's flags say which loop the fused kernels run over it (solver/lbm/kernels.py): lines with
neither ``WALL`` nor ``PSM`` take the branch-free path over the whole line; lines with either are
split into runs (``Fluid.runs``); ``ALL_SOLID`` lines are skipped. ``WALL``, ``NEAR_WALL`` and
``ALL_SOLID`` follow from the wall mask alone; ``PSM`` from B > 0, set by
:meth:`solver.lbm.fluid.Fluid.update_flags` (a full scan) or by
:meth:`~solver.lbm.fluid.Fluid.mark_psm_lines` (only the lines a coupling maps).
"""
WALL = 1          # a wall solid node in the line
NEAR_WALL = 2     # a wall solid node in the line or one of its 8 neighbour lines (informational)
PSM = 4           # a node with B > 0 (and not wall solid) in the line
ALL_SOLID = 8     # every node of the line is wall solid: skipped
