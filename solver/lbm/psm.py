"""Partially saturated method (PSM): solid fraction ε per node and the weighting B(ε, τ).

The node operator itself (NEBB or superposition Ω^s, fused into the stream–collide kernel) is in
:mod:`solver.lbm.psm_node`; this module maps particles to per-node fields:

* ε from the linear distance approximation (docs/design.md §4.2), ε = clamp(R − 0.084/R + 0.5 − r, 0, 1),
  r = distance of the node centre from the sphere centre, R the radius (lattice units); or from
  exact sub-sampling of the node cube (``subsample`` points per axis) as the verification option;
* the weighting B(ε, τ): "B2" = ε(τ − ½)/((1 − ε) + (τ − ½)) (Noble & Torczynski 1998; the
  default, the paper's) or "B1" = ε (:func:`psm_weight` chooses; :data:`WEIGHTINGS`).

Coordinates: node (i, j, k) has its centre at (i + 0.5 − o_x, j + 0.5, k + 0.5) in lattice units
(see :mod:`solver.lbm.geometry`); pass ``origin_x = o_x``. y and z wrap periodically over ny, nz;
x wraps over nx only when ``periodic_x`` (the sphere benchmark boxes).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from solver.errors import ParameterError


@njit(cache=True)
def b_weight(eps, tau):
    """PSM weighting B = ε(τ − ½)/((1 − ε) + (τ − ½)) (Noble & Torczynski 1998, eq. B2).

    ε: solid fraction of the node (0..1, dimensionless); τ: relaxation time (time steps).
    """
    t = tau - 0.5
    return eps * t / ((1.0 - eps) + t)


@njit(cache=True)
def b_weight_b1(eps, tau):
    """PSM weighting B = ε, Noble & Torczynski's (1998) first weighting function ("B1"; Owen,
    Leonardi & Feng 2011, Int. J. Numer. Meth. Engng 87, 66, compare it with B2).

    ε: solid fraction of the node (0..1); τ is not used (kept for the common signature).
    """
    return eps


#: the PSM weightings by name (the scene's ``psm_weighting``) -> code of :func:`psm_weight`
WEIGHTINGS = {"B2": 2, "B1": 1}


@njit(cache=True)
def psm_weight(eps, tau, weighting):
    """B(ε, τ) of the weighting with code ``weighting`` (:data:`WEIGHTINGS`: 2 = :func:`b_weight`,
    1 = :func:`b_weight_b1`)."""
    if weighting == 1:
        return b_weight_b1(eps, tau)
    return b_weight(eps, tau)


def weighting_code(name: str) -> int:
    """The :data:`WEIGHTINGS` code of ``name`` ("B2" or "B1"); ParameterError otherwise."""
    if name not in WEIGHTINGS:
        raise ParameterError("psm_weighting", f"must be one of {', '.join(WEIGHTINGS)}, got {name!r}")
    return WEIGHTINGS[name]


#: constant of the linear ε approximation (Noble & Torczynski 1998, as in the paper's TCLB code)
LINEAR_A = 0.084
#: ε methods by name: the linear approximation (production), n³ sub-sampling (verification), and
#: "tclb": the linear ε with the paper's own code's reach and sharing rule (an ablation; the
#: mapping visits nodes within R + √3 and :func:`solver.coupling.map_kernels._scatter_tclb`
#: documents the rule); "tclb_split": that reach and plain-mean solid velocity with the force split
#: by ε share as in "linear" (an ablation that isolates the rule's force count)
EPS_METHODS = {"linear": 0, "exact": 1, "tclb": 2, "tclb_split": 3}
_HALF_DIAG = 0.8660254037844386   # √3/2: half the diagonal of a unit cell
#: TCLB's reach (``models/particles/d3q27_PSM``): a particle takes part at every node whose centre
#: lies within R + √3 of its centre (its surface within √3 δx of the node)
TCLB_REACH = 1.7320508075688772


@njit(cache=True)
def eps_linear(r, R):
    """Solid fraction of a node at distance r from a sphere centre of radius R (lattice units).

    Linear distance approximation ε = clamp(R − 0.084/R + 0.5 − r, 0, 1) (docs/design.md §4.2, as
    in the paper's TCLB code; the 0.084/R term keeps the sphere volume right to first order).
    """
    e = R - LINEAR_A / R + 0.5 - r
    if e <= 0.0:
        return 0.0
    if e >= 1.0:
        return 1.0
    return e


@njit(cache=True)
def eps_node(dx, dy, dz, R, method, nsub):
    """ε of the node whose centre is at (dx, dy, dz) from the centre of a sphere of radius R.

    ``method`` 0 and 2: :func:`eps_linear`; 1: the volume fraction of the node's unit cell inside the
    sphere by midpoint sub-sampling with ``nsub``³ points (cells wholly inside or outside are
    classified without sampling). Lattice units. The one definition the coupling's mapping and
    the verification helpers below both use.
    """
    r = math.sqrt(dx * dx + dy * dy + dz * dz)      # math, not np: numba-cuda has no scalar np.sqrt
    if method != 1:
        return eps_linear(r, R)
    if r + _HALF_DIAG <= R:
        return 1.0
    if r - _HALF_DIAG >= R:
        return 0.0
    inv = 1.0 / nsub
    R2 = R * R
    cnt = 0
    for a in range(nsub):
        px = dx - 0.5 + (a + 0.5) * inv
        px2 = px * px
        for b in range(nsub):
            py = dy - 0.5 + (b + 0.5) * inv
            pxy = px2 + py * py
            if pxy > R2:
                continue
            for c in range(nsub):
                pz = dz - 0.5 + (c + 0.5) * inv
                if pxy + pz * pz <= R2:
                    cnt += 1
    return cnt / (nsub * nsub * nsub)


@njit(cache=True)
def visit_radius(R, method):
    """Radius about a sphere's centre beyond which no node centre has ε > 0 (lattice units):
    R + ½ − 0.084/R for the linear ε, R + √3/2 for the sub-sampled one; for "tclb" and
    "tclb_split" the radius of the nodes a particle takes part in, R + √3 (its ε is 0 beyond R + ½ − 0.084/R)."""
    if method == 0:
        return R + 0.5 - LINEAR_A / R
    return R + _HALF_DIAG if method == 1 else R + TCLB_REACH


@njit(cache=True)
def _wrap(i, n, periodic):
    if periodic:
        return i % n
    return i


@njit(cache=True)
def add_sphere_fraction(eps, us, center, radius, velocity, origin_x, periodic_x, subsample):
    """Accumulate the solid fraction of one sphere into ``eps`` (nx, ny, nz) and set ``us``.

    center (3,), radius, velocity (3,) in lattice units in the frame of the module docstring.
    ``subsample`` = 0 uses the linear approximation, n > 0 exact n³ sub-sampling of each node.
    ``us`` (3, nx, ny, nz) gets the rigid-body velocity at nodes the sphere touches (no rotation).
    ε is capped at 1 where spheres overlap. Returns the sum of added ε (the sphere's volume in
    δx³ as the lattice sees it).
    """
    nx, ny, nz = eps.shape
    cx = center[0] + origin_x - 0.5  # node index coordinate of the centre
    cy = center[1] - 0.5
    cz = center[2] - 0.5
    reach = radius + 1.0
    i0 = int(math.floor(cx - reach))
    i1 = int(math.ceil(cx + reach))
    j0 = int(math.floor(cy - reach))
    j1 = int(math.ceil(cy + reach))
    k0 = int(math.floor(cz - reach))
    k1 = int(math.ceil(cz + reach))
    total = 0.0
    for ii in range(i0, i1 + 1):
        i = _wrap(ii, nx, periodic_x)
        if i < 0 or i >= nx:
            continue
        dx = ii - cx
        for jj in range(j0, j1 + 1):
            j = jj % ny
            dy = jj - cy
            for kk in range(k0, k1 + 1):
                k = kk % nz
                dz = kk - cz
                r = math.sqrt(dx * dx + dy * dy + dz * dz)
                if r > radius + 0.9:
                    continue
                e = eps_node(dx, dy, dz, radius, 1 if subsample > 0 else 0, subsample)
                if e <= 0.0:
                    continue
                old = eps[i, j, k]
                new = old + e
                if new > 1.0:
                    new = 1.0
                total += new - old
                eps[i, j, k] = new
                us[0, i, j, k] = velocity[0]
                us[1, i, j, k] = velocity[1]
                us[2, i, j, k] = velocity[2]
    return total


@njit(cache=True)
def b_from_eps(eps, tau, out, weighting=2):
    """Fill ``out`` with B(ε, τ) node by node (:func:`psm_weight` of code ``weighting``, default
    B2); arrays (nx, ny, nz)."""
    e = eps.ravel()
    o = out.ravel()
    for n in range(e.size):
        o[n] = psm_weight(e[n], tau, weighting) if e[n] > 0.0 else 0.0


def sphere_fields(shape, centers, radius, tau, velocities=None, origin_x=0.0, periodic_x=True,
                  subsample=0, weighting="B2"):
    """ε, B (nx, ny, nz) and u_s (3, nx, ny, nz) for spheres of one radius (lattice units).

    centers (n, 3) and velocities (n, 3) in lattice units in the frame of the module docstring.
    ``weighting``: "B2" or "B1" (:data:`WEIGHTINGS`). Returns (eps, B, us). Convenience for the verification cases; the coupling does the same per
    particle with :func:`add_sphere_fraction`.
    """
    eps = np.zeros(shape)
    us = np.zeros((3,) + tuple(shape))
    centers = np.atleast_2d(np.asarray(centers, dtype=np.float64))
    if velocities is None:
        velocities = np.zeros_like(centers)
    velocities = np.atleast_2d(np.asarray(velocities, dtype=np.float64))
    for c, v in zip(centers, velocities):
        add_sphere_fraction(eps, us, c, float(radius), v, float(origin_x), bool(periodic_x),
                            int(subsample))
    B = np.empty_like(eps)
    b_from_eps(eps, float(tau), B, weighting_code(weighting))
    return eps, B, us
