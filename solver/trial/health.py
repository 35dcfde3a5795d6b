"""Numerical-failure detection for a coupled trial (docs/design.md §5): a trial whose numbers are
no longer physics ends as ``failed`` with a diagnosis, never as a Bernoulli outcome.

Checks and thresholds: non-finite values (NaN/Inf) in any state array; lattice Mach
number Ma = |u|·√3 (c_s = 1/√3 in lattice units) above 0.3; the density outside 1 ± 0.8 (lattice
units, :data:`DENSITY_DEV_MAX`) at a fluid node no particle covers fully (B < 1), and ρ ≤ 0 at one
a particle covers fully (B = 1: the particle's interior fluid, which the bound does not read,
docs/design.md §8 item 13); particle overlap above 5 % of d,
particle–particle (minimum image in y) and particle–wall (the recessed planes and the ridge boxes).
Each function returns a one-line diagnosis string, or ``None`` when healthy. Lengths in any
consistent unit (the DEM's SI or lattice units); velocities for the Mach check in lattice units.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.spatial import cKDTree

MACH_MAX = 0.3
#: |ρ − 1| above which a fluid node is an instability running away, not a pressure: the weakly
#: compressible LBM stands for incompressible flow only while Δρ/ρ ≪ 1 (p = ρ c_s²), and the
#: whole pressure drop of a clogged paper cell is 3 G l ≈ 0.05 in ρ. Measured (docs/design.md
#: §4.8): halfway bounce-back trials peak at |ρ − 1| ≈ 0.1 next to particles at contact; a trial
#: with the calibrated radius at d/δx 6 had one transient node at ρ 0.49 and ranged 0.68–1.3
#: before and after it; the sub-grid-wall trial that blew up ran away through ρ 0.54 (step
#: 1 200), 0.31 (9 500) and 0.13 (10 500) before its Mach check stopped it at D̄ 19–23. So the bar
#: sits between the transient and the runaway. It bounds the nodes a particle does not cover
#: fully (B < 1): the interior nodes (B = 1) hold a neutral mode of the NEBB operator that the flow
#: does not see (docs/design.md §8 item 13; solver/verification/psm_interior.py measures it)
DENSITY_DEV_MAX = 0.8
OVERLAP_MAX_D = 0.05


def check_finite(**arrays) -> str | None:
    """'non-finite values in NAME (k of n)' for the first array holding NaN/Inf, else None."""
    for name, a in arrays.items():
        a = np.asarray(a)
        if a.dtype.kind in "fc":
            bad = ~np.isfinite(a)
            if bad.any():
                return f"non-finite values in {name} ({int(bad.sum())} of {a.size})"
    return None


def lattice_mach(u_lu) -> float:
    """max_nodes |u|·√3 for a velocity field (3, …) or (…, 3), lattice units (NaN if any NaN)."""
    u = np.asarray(u_lu, dtype=np.float64)
    if u.shape[0] == 3 and (u.ndim > 2 or u.shape[-1] != 3):
        s2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2]
    elif u.shape[-1] == 3:
        s2 = u[..., 0] * u[..., 0] + u[..., 1] * u[..., 1] + u[..., 2] * u[..., 2]
    else:
        raise ValueError(f"velocity field shape {u.shape} has no component axis of length 3")
    if s2.size == 0:
        return 0.0
    m = float(np.max(s2))          # NaN propagates through np.max
    return math.sqrt(m) * math.sqrt(3.0)


def mach_problem(u_lu, limit: float = MACH_MAX) -> str | None:
    """'lattice Mach number … exceeds …' when the field's Ma is above ``limit`` (or NaN), else
    None. A trial's health check; the up-front refusal of a target velocity is
    :func:`solver.lbm.fluid.check_mach`, which raises."""
    ma = lattice_mach(u_lu)
    if not ma <= limit:
        return f"lattice Mach number {ma:.3g} exceeds {limit:g}"
    return None


def _density_deviation(rho_lu, solid) -> tuple[np.ndarray, np.ndarray, int]:
    """(ρ, |ρ − 1| at fluid nodes (0 at solid ones), flat index of the largest, NaN first);
    index −1 for an empty field."""
    rho = np.asarray(rho_lu, dtype=np.float64)
    dev = np.where(np.asarray(solid) == 0, np.abs(rho - 1.0), 0.0)
    if dev.size == 0:
        return rho, dev, -1
    return rho, dev, int(np.argmax(np.where(np.isnan(dev), np.inf, dev)))


def density_deviation_max(rho_lu, solid) -> float:
    """max over fluid nodes (``solid`` == 0) of |ρ − 1|, lattice units; NaN if any is NaN, 0 for
    an empty field. The quantity :func:`density_problem` bounds, recorded in a trial's health
    series so that a failure shows whether it ran away or spiked."""
    _, dev, k = _density_deviation(rho_lu, solid)
    return 0.0 if k < 0 else float(dev.flat[k])


def psm_node_context(B: float) -> str:
    """Where a node lies with respect to the particles, from the PSM weight B the last step used
    there: inside a particle (B = 1, the node's populations are the particle's interior fluid,
    reflected every step), partly covered, or free fluid."""
    where = ("inside a particle" if B >= 1.0 - 1e-12 else "partly covered by a particle" if B > 0
             else "no particle")
    return f"PSM weight B {B:.2f} there: {where}"


def density_failure(rho_lu, solid, limit: float = DENSITY_DEV_MAX,
                    interior=None) -> tuple[str, tuple[int, ...]] | None:
    """(diagnosis, node) of the density check, or None when it passes; lattice units.

    'local fluid density … outside 1 ± …' for the fluid node (``solid`` == 0, not ``interior``)
    farthest from ρ = 1 when that is more than ``limit`` away (or NaN); 'fluid density … inside a
    particle is not positive' for an ``interior`` node (a particle covers it fully, B = 1) whose
    density is ≤ 0 (or NaN). The interior nodes are left out of the bound: their density is a
    neutral mode of the NEBB operator that does not change the flow (docs/design.md §8 item 13;
    raised to 1.8 it settles at 1.36 and the flow through a sphere array differs by 9e-7,
    :func:`solver.verification.psm_interior.interior_excess_response`), while a density ≤ 0 is
    no fluid at all."""
    rho = np.asarray(rho_lu, dtype=np.float64)
    excluded = np.asarray(solid) != 0
    if interior is not None:
        interior = np.asarray(interior, dtype=bool) & ~excluded
        if interior.any():
            where = np.flatnonzero(interior)
            vals = rho.reshape(-1)[where]
            k = int(where[np.argmin(np.where(np.isnan(vals), -np.inf, vals))])
            if not rho.flat[k] > 0:
                node = tuple(int(i) for i in np.unravel_index(k, rho.shape))
                return (f"fluid density {rho.flat[k]:.3g} at node {node} inside a particle is "
                        "not positive (an instability of the particle's interior fluid)", node)
        excluded = excluded | interior
    _, dev, k = _density_deviation(rho, excluded)
    if k < 0 or dev.flat[k] <= limit:
        return None
    node = tuple(int(i) for i in np.unravel_index(k, dev.shape))
    return (f"local fluid density {rho.flat[k]:.3g} at node {node} outside 1 ± {limit:g} "
            "(an instability: the weakly compressible LBM no longer stands for the flow)", node)


def density_problem(rho_lu, solid, limit: float = DENSITY_DEV_MAX, interior=None) -> str | None:
    """:func:`density_failure`'s diagnosis alone (None when the check passes)."""
    r = density_failure(rho_lu, solid, limit, interior)
    return None if r is None else r[0]


def max_overlaps(pos, radius: float, h: float, x_lo: float, x_hi: float,
                 obstacles=None) -> tuple[float, tuple, float, int]:
    """(largest particle–particle overlap, its pair (i, j), largest particle–wall overlap, its
    particle). Overlap = 2R − centre distance (pairs, minimum image in y), R − gap (walls: the
    recessed planes at x_lo, x_hi and the (n, 6) obstacle boxes, y images). 0 when none overlap."""
    pos = np.asarray(pos, dtype=np.float64).reshape(-1, 3)
    n = len(pos)
    pp, pair, pw, who = 0.0, (-1, -1), 0.0, -1
    if n == 0:
        return pp, pair, pw, who
    if n > 1:
        lo = pos.min(0)
        ext = pos.max(0) - lo
        data = pos - lo
        data[:, 1] = np.mod(pos[:, 1], h)
        data[data[:, 1] >= h, 1] = 0.0          # mod of a tiny negative can round to h
        box = np.array([ext[0] + 4 * radius + 1.0, h, ext[2] + 4 * radius + 1.0])
        tree = cKDTree(data, boxsize=box)
        pairs = tree.query_pairs(2 * radius, output_type="ndarray")
        if len(pairs):
            d = pos[pairs[:, 0]] - pos[pairs[:, 1]]
            d[:, 1] -= h * np.round(d[:, 1] / h)
            ov = 2 * radius - np.sqrt((d * d).sum(1))
            k = int(np.argmax(ov))
            if ov[k] > 0:
                pp, pair = float(ov[k]), (int(pairs[k, 0]), int(pairs[k, 1]))
    wall = np.maximum(radius - (pos[:, 0] - x_lo), radius - (x_hi - pos[:, 0]))
    if obstacles is not None and len(obstacles):
        b = np.asarray(obstacles, dtype=np.float64).reshape(-1, 6)[None]
        px, py, pz = pos[:, 0:1], pos[:, 1:2], pos[:, 2:3]
        dx = np.maximum(np.maximum(b[..., 0] - px, px - b[..., 1]), 0.0)
        dz = np.maximum(np.maximum(b[..., 4] - pz, pz - b[..., 5]), 0.0)
        dy = np.full(dx.shape, np.inf)
        for s in (-h, 0.0, h):
            dy = np.minimum(dy, np.maximum(np.maximum(b[..., 2] - (py + s), (py + s) - b[..., 3]), 0.0))
        gap = np.sqrt(dx * dx + dy * dy + dz * dz).min(1)
        wall = np.maximum(wall, radius - gap)
    k = int(np.argmax(wall))
    if wall[k] > 0:
        pw, who = float(wall[k]), k
    return pp, pair, pw, who


def check_overlap(pos, radius: float, h: float, x_lo: float, x_hi: float, obstacles=None,
                  limit_d: float = OVERLAP_MAX_D) -> str | None:
    """Diagnosis when an overlap exceeds ``limit_d`` · d (d = 2R), else None."""
    return overlap_problem(max_overlaps(pos, radius, h, x_lo, x_hi, obstacles), radius, limit_d)


def overlap_problem(overlaps: tuple, radius: float, limit_d: float = OVERLAP_MAX_D) -> str | None:
    """:func:`check_overlap`'s diagnosis from :func:`max_overlaps`' result."""
    pp, (i, j), pw, k = overlaps
    d = 2 * radius
    if pp > limit_d * d:
        return f"particle overlap {100 * pp / d:.2f} % of d between particles {i} and {j} exceeds {100 * limit_d:g} %"
    if pw > limit_d * d:
        return f"particle–wall overlap {100 * pw / d:.2f} % of d (particle {k}) exceeds {100 * limit_d:g} %"
    return None


def diagnose(*, arrays: dict | None = None, u_lu=None, pos=None, radius: float | None = None,
             h: float | None = None, x_lo: float = 0.0, x_hi: float | None = None,
             obstacles=None) -> str | None:
    """Run the checks that were given inputs, cheapest first; the first diagnosis or None."""
    if arrays:
        r = check_finite(**arrays)
        if r:
            return r
    if u_lu is not None:
        r = mach_problem(u_lu)
        if r:
            return r
    if pos is not None:
        r = check_overlap(pos, radius, h, x_lo, x_hi, obstacles)
        if r:
            return r
    return None
