"""Sub-grid walls: interpolated bounce-back with weights exact for plane Poiseuille at BGK τ = 1.

Halfway bounce-back puts every wall halfway between a fluid node and a wall solid node, so a
wall plane can only sit on a node boundary. Here the solid is a set of closed axis-aligned boxes
in lattice coordinates (the frame of :mod:`solver.lbm.geometry`: node (i, j, k) centred at
(i + ½ − o_x, j + ½, k + ½)). Each wall link (fluid node x_f, direction c_i with x_f + c_i wall
solid) carries the fraction q of the link at which the ray x_f + t c_i first enters a box
(exact slab intersection). After each time step the population that came back from the wall,
f_ī(x_f) (halfway bounce-back gave it f*_i(x_f), post-collision, of the step before), is
replaced by a weighted sum of post-collision populations that are all still in the lattice
after streaming: A = f*_i(x_f) (the bounced value), B = f*_i(x_f − c_i) (now f_i(x_f)) and
D = f*_ī(x_f) (now f_ī(x_f − c_i)).

Scheme "parabolic" (production). At BGK τ = 1 the post-collision population is the equilibrium
plus the Guo source, so the steady plane Poiseuille flow u(s) along a link is reproduced exactly
when the returned population equals the bulk value f*_ī at x_f + c_i of the parabola continued
into the wall. With κ_A A + κ_B B + κ_D D (Σκ = 1, P = κ_A − κ_D, R = κ_B) that holds for every
wall shear and body force iff

    P q + R (1 + q) = 1 − q,   3[P q² + R (1 + q)²] − (P + R)/2 = ½ − 3(1 − q)²,

i.e. R = (1 − 6q + 6q²)/(1 + 6q + 6q²), P = (1 − q − R(1 + q))/q. The weights are ≥ 0 for
q ∈ [(3 + √3)/6, 3/2]; below that (q = ½: κ = 13/11, −1/11, −1/11) the scheme was measured
unstable, so the wall mask makes a node wall solid when its centre lies closer than
:data:`PARABOLIC_MARGIN` = (3 + √3)/6 ≈ 0.79 to the solid, which puts every link at
q ∈ [0.79, 1.79). Links along an axis (no momentum tangential to the face they cross) and links
with q > 3/2 (ridge corners) take the linear interpolation's q ≥ ½ branch,
f*_i(x_f)/(2q) + (1 − 1/(2q)) f*_ī(x_f), convex. It is derived for BGK τ = 1 only (the Fluid
refuses it otherwise).

Schemes "linear" and "quadratic" (Bouzidi, Firdaouss & Lallemand 2001; wall mask: centre in the
solid, q ∈ (0, 1]) are kept for comparison: at BGK τ = 1 they leave a q-dependent slip of the
order of halfway bounce-back's (≈ 1.4 % of the flow rate at W = 10.8 δx, measured).

A link whose x_f − c_i is itself wall solid (a gap of one node), or whose ray misses the boxes
(grazing a corner of the grown mask), keeps halfway bounce-back (counted in ``n_fallback``).
What the interpolation adds to a link's population is taken from the rest population f_0 of the
same node, so each node keeps the mass halfway bounce-back gives it (mass is conserved to
round-off). The correction is a gather of a few values per link into a buffer and a scatter:
O(links), no work on other nodes.

Slot of population j of node x in the AA layout (:mod:`solver.lbm.kernels`): after an odd step
(parity 0) ``A_j[x]``; after an even step (parity 1) ``A_j̄[x − c_j]``, or ``A_j[x]`` when x − c_j is
wall solid. Lattice units throughout.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from solver.errors import ParameterError
from solver.lbm.lattice import C, OPP, Q

#: q closer to ½ than this is halfway bounce-back already (no correction)
HALFWAY_TOL = 1e-12


def node_centres(shape, o_x: int):
    """(nx, ny, nz, 3) lattice coordinates of the node centres (frame of solver.lbm.geometry)."""
    nx, ny, nz = shape
    x = np.arange(nx) + 0.5 - o_x
    y = np.arange(ny) + 0.5
    z = np.arange(nz) + 0.5
    return np.stack(np.meshgrid(x, y, z, indexing="ij"), axis=-1)


def periodic_boxes(boxes, ny: int, nz: int) -> np.ndarray:
    """The boxes (n, 6: xlo, xhi, ylo, yhi, zlo, zhi) and their images shifted by ±ny in y and
    ±nz in z (the lattice is periodic there), as (9n, 6)."""
    b = np.asarray(boxes, dtype=np.float64).reshape(-1, 6)
    out = []
    for sy in (-ny, 0, ny):
        for sz in (-nz, 0, nz):
            s = b.copy()
            s[:, 2:4] += sy
            s[:, 4:6] += sz
            out.append(s)
    return np.concatenate(out) if len(b) else b


def inside(points, boxes, margin: float = 0.0) -> np.ndarray:
    """Bool per point (…, 3): the point lies in one of the closed boxes (n, 6) (``margin`` 0), or
    closer than ``margin`` to one along every axis (the box grown by ``margin``, open)."""
    p = np.asarray(points, dtype=np.float64)
    res = np.zeros(p.shape[:-1], dtype=bool)
    for b in np.asarray(boxes, dtype=np.float64).reshape(-1, 6):
        if margin > 0.0:
            m = margin
            res |= ((p[..., 0] > b[0] - m) & (p[..., 0] < b[1] + m) & (p[..., 1] > b[2] - m)
                    & (p[..., 1] < b[3] + m) & (p[..., 2] > b[4] - m) & (p[..., 2] < b[5] + m))
        else:
            res |= ((p[..., 0] >= b[0]) & (p[..., 0] <= b[1]) & (p[..., 1] >= b[2])
                    & (p[..., 1] <= b[3]) & (p[..., 2] >= b[4]) & (p[..., 2] <= b[5]))
    return res


def solid_mask(shape, o_x: int, boxes, scheme: str = "parabolic") -> np.ndarray:
    """uint8 wall mask for ``scheme`` (boxes already periodic, see :func:`periodic_boxes`): 1
    where the node centre lies closer than ½ to the solid ("parabolic": every wall link then
    has q ∈ [½, 3/2)), or in it (the Bouzidi schemes: q ∈ (0, 1])."""
    return inside(node_centres(shape, o_x), boxes, SCHEMES[scheme][1]).astype(np.uint8)


def entry_fraction(start, direction, boxes, tmax: float = 1.0) -> np.ndarray:
    """Per ray (m, 3 starts; m, 3 directions) the smallest t ∈ [0, tmax] at which start + t·dir
    enters a closed box (slab method); +inf where it enters none."""
    p = np.asarray(start, dtype=np.float64)
    d = np.asarray(direction, dtype=np.float64)
    best = np.full(p.shape[0], np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        for b in np.asarray(boxes, dtype=np.float64).reshape(-1, 6):
            t0 = np.zeros(p.shape[0])
            t1 = np.full(p.shape[0], float(tmax))
            for a in range(3):
                lo, hi = b[2 * a], b[2 * a + 1]
                da = d[:, a]
                pa = p[:, a]
                moving = da != 0
                ta = np.where(moving, (lo - pa) / da, -np.inf)
                tb = np.where(moving, (hi - pa) / da, np.inf)
                tlo = np.minimum(ta, tb)
                thi = np.maximum(ta, tb)
                # not moving along a: inside the slab for all t, or never
                outside = ~moving & ((pa < lo) | (pa > hi))
                t0 = np.maximum(t0, np.where(moving, tlo, 0.0))
                t1 = np.minimum(t1, np.where(moving, thi, float(tmax)))
                t1 = np.where(outside, -1.0, t1)
            hit = t0 <= t1
            best = np.where(hit & (t0 < best), t0, best)
    return best


def wall_link_fractions(solid, o_x: int, boxes):
    """The wall links of ``solid`` (uint8 (nx, ny, nz), from :func:`solid_mask` of the same
    periodic ``boxes``) and their fractions: (flat fluid node index, direction i into the wall,
    q) arrays, one entry per link, q = where the link's ray first enters a box, in link lengths
    (up to 2). A ray that misses every box (a link grazing a corner of the grown boxes) gets
    q = NaN: :class:`InterpolatedWalls` gives it halfway bounce-back."""
    shape = solid.shape
    fluid = solid == 0
    centres = node_centres(shape, o_x)
    idx = np.arange(solid.size, dtype=np.int64).reshape(shape)
    nodes, dirs, qs = [], [], []
    for i in range(1, Q):
        c = tuple(int(v) for v in C[i])
        # solid[x + c_i] at x: roll by −c_i
        nb_solid = np.roll(solid, shift=tuple(-v for v in c), axis=(0, 1, 2)) != 0
        sel = fluid & nb_solid
        if not sel.any():
            continue
        start = centres[sel]
        q = entry_fraction(start, np.broadcast_to(C[i].astype(np.float64), start.shape), boxes, 2.0)
        q = np.where(np.isfinite(q) & (q > 0.0), q, np.nan)
        nodes.append(idx[sel])
        dirs.append(np.full(int(sel.sum()), i, dtype=np.int64))
        qs.append(q)
    if not nodes:
        return np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0)
    return np.concatenate(nodes), np.concatenate(dirs), np.concatenate(qs)


def _upstream(nodes, ci, shape, k):
    """Flat index of x − k·c_i (periodic wrap like the lattice)."""
    nx, ny, nz = shape
    x, rem = np.divmod(nodes, ny * nz)
    y, z = np.divmod(rem, nz)
    return (((x - k * ci[:, 0]) % nx) * ny + (y - k * ci[:, 1]) % ny) * nz + (z - k * ci[:, 2]) % nz


def link_terms(q, scheme: str):
    """Weights per link: (3, m) coefficients of the three terms (see module) for ``scheme``
    "parabolic", "linear" (third weight 0) or "quadratic"; they sum to 1."""
    q = np.asarray(q, dtype=np.float64)
    if scheme == "parabolic":
        # exact for the body-force-driven plane Poiseuille flow of BGK τ = 1 (docs/design.md):
        # P = κ_A − κ_D, R = κ_B with κ_A + κ_B + κ_D = 1
        R = (1.0 - 6.0 * q + 6.0 * q * q) / (1.0 + 6.0 * q + 6.0 * q * q)
        P = (1.0 - q - R * (1.0 + q)) / q
        return np.stack([0.5 * (1.0 - R + P), R, 0.5 * (1.0 - R - P), 0.0 * q])
    small = q < 0.5
    if scheme == "linear":
        a = np.where(small, 2.0 * q, 0.5 / q)
        return np.stack([a, 1.0 - a, np.zeros_like(q), np.zeros_like(q)])
    a = np.where(small, q * (1.0 + 2.0 * q), 1.0 / (q * (2.0 * q + 1.0)))
    b = np.where(small, 1.0 - 4.0 * q * q, (2.0 * q - 1.0) / q)
    c = np.where(small, -q * (1.0 - 2.0 * q), -(2.0 * q - 1.0) / (2.0 * q + 1.0))
    return np.stack([a, b, c, np.zeros_like(q)])


#: wall-mask margin of "parabolic": a node closer than this to the solid is wall solid, so its
#: links have q ≥ (3 + √3)/6, where the scheme's weights are ≥ 0 up to q = 3/2 (R ≥ 0)
PARABOLIC_MARGIN = (3.0 + 3.0 ** 0.5) / 6.0
#: schemes: (upstream fluid nodes a link needs, margin of the wall mask: solid within it)
SCHEMES = {"parabolic": (1, PARABOLIC_MARGIN), "linear": (1, 0.0), "quadratic": (2, 0.0)}


class InterpolatedWalls:
    """The per-link slot tables and weights of the interpolated bounce-back for one lattice.

    Built from the wall links (:func:`wall_link_fractions`), the wall mask and the population
    buffer's stride (``Fluid._stride``). ``scheme`` "quadratic" (default; where x_f − 2c_i is wall
    solid the link falls back to "linear", and where x_f − c_i is, to halfway bounce-back) or
    "linear". :meth:`apply` corrects the populations in place after a step that left the lattice
    at ``parity``."""

    def __init__(self, solid, nodes, dirs, q, stride: int, scheme: str = "parabolic"):
        if scheme not in SCHEMES:
            raise ParameterError("walls.scheme", f"must be one of {', '.join(SCHEMES)}, got {scheme!r}")
        shape = solid.shape
        q = np.asarray(q, float)
        # halfway bounce-back already (Bouzidi at q = ½), or a ray that missed the boxes
        sel = np.isfinite(q) & ((np.abs(q - 0.5) > HALFWAY_TOL) | (scheme == "parabolic"))
        self.n_links = int(len(q))
        self.n_missed = int((~np.isfinite(q)).sum())
        nodes, dirs, q = np.asarray(nodes)[sel], np.asarray(dirs)[sel], q[sel]
        ci = C[dirs]
        up1, up2 = _upstream(nodes, ci, shape, 1), _upstream(nodes, ci, shape, 2)
        flat_solid = solid.reshape(-1) != 0
        halfway = flat_solid[up1]
        linear = ~halfway & (flat_solid[up2] | (scheme == "linear"))
        quad = ~halfway & ~linear & (scheme == "quadratic")
        #: links left with halfway bounce-back (missed rays, x_f − c_i wall solid) or, for
        #: "quadratic", taken down to "linear" (x_f − 2c_i wall solid)
        self.n_fallback = self.n_missed + int(halfway.sum()) + (
            int(linear.sum()) if scheme == "quadratic" else 0)
        keep = ~halfway
        nodes, dirs, q, up1, up2, quad = nodes[keep], dirs[keep], q[keep], up1[keep], up2[keep], quad[keep]
        opp = OPP[dirs]
        if scheme == "parabolic":
            coef = link_terms(q, "parabolic")
            # links along an axis carry no momentum tangential to a face they cross: linear
            # Bouzidi (q ≥ ½ branch, convex) there; the parabolic weights made them unstable
            # (and beyond q = 3/2, at ridge corners, where the parabolic weights turn negative)
            normal = (np.abs(ci[keep]).sum(axis=1) == 1) | (q > 1.5)
            a = 0.5 / q
            coef = np.where(normal[None, :], np.stack([a, 0.0 * q, 1.0 - a, 0.0 * q]), coef)
            # terms: f_ī(x_f) = f*_i(x_f), f_i(x_f) = f*_i(x_f − c_i), f_ī(x_f − c_i) = f*_ī(x_f)
            pops = [opp, dirs, opp, opp]
            where = [nodes, nodes, up1, nodes]                 # (a zero-weight fourth term)
        else:
            coef = np.where(quad[None, :], link_terms(q, "quadratic"), link_terms(q, "linear"))
            small = q < 0.5
            # term 0: f_ī(x_f) (the bounced value f*_i(x_f)); terms 1, 2: f_i(x_f), f_i(x_f − c_i)
            # for q < ½, f_ī(x_f − c_i), f_ī(x_f − 2c_i) for q ≥ ½ (f* one and two links upstream)
            pops = [opp, np.where(small, dirs, opp), np.where(small, dirs, opp)]
            where = [nodes, np.where(small, nodes, up1), np.where(small, up1, up2)]
            where[2] = np.where(quad, where[2], where[0])      # linear links: a zero-weight term
            pops.append(opp)
            where.append(nodes)
        self.q = q
        self.coef = np.ascontiguousarray(coef)
        self.slots = np.ascontiguousarray(np.stack([
            np.stack([self._slot(p, solid, pops[t], where[t], stride) for t in range(3)])
            for p in (0, 1)]))                               # (parity, term, link)
        #: the rest population of each link's fluid node (slot 0·stride + node at both parities)
        #: takes what the interpolation adds, so every node keeps halfway bounce-back's mass
        self.rest = np.ascontiguousarray(nodes.astype(np.int64))
        self.upstream = np.ascontiguousarray(up1.astype(np.int64))     # x_f − c_i of each link
        self._tmp = np.zeros(len(q))

    @staticmethod
    def _slot(parity, solid, pop, node, stride):
        """Flat buffer index of population ``pop`` of node ``node`` at ``parity`` (see module)."""
        if parity == 0:
            return pop * stride + node
        s = _upstream(node, C[pop], solid.shape, 1)
        wall = solid.reshape(-1)[s] != 0
        return np.where(wall, pop * stride + node, OPP[pop] * stride + s)

    def apply(self, buf, parity: int, covered=None) -> None:
        """Replace the bounced-back populations in ``buf`` by the interpolation (lattice left at
        ``parity`` by the last step). ``covered`` (flat PSM weight B per node, optional): links
        whose fluid node or the node upstream of it (x_f − c_i) has B > 0 keep halfway
        bounce-back this step. A particle there stands between the node and the wall, so the
        profile the interpolation assumes along the link does not exist (docs/design.md §4.8)."""
        use = covered is not None
        _apply(buf, self.slots[parity], self.coef, self.rest, self.upstream,
               covered if use else self._tmp, use, self._tmp)


@njit(cache=True)
def _apply(buf, slots, coef, rest, upstream, covered, use_covered, tmp):
    """Each link's returned population is the weighted sum of its terms, and the rest population
    of its node takes the difference (:class:`InterpolatedWalls`). With ``use_covered``, links
    whose node or upstream node has ``covered`` > 0 keep the bounced value (halfway bounce-back)
    and leave their rest population alone."""
    for k in range(slots.shape[1]):
        if use_covered and (covered[rest[k]] > 0.0 or covered[upstream[k]] > 0.0):
            tmp[k] = buf[slots[0, k]]
            continue
        v = 0.0
        for t in range(slots.shape[0]):
            v += coef[t, k] * buf[slots[t, k]]
        tmp[k] = v
    for k in range(slots.shape[1]):
        buf[rest[k]] -= tmp[k] - buf[slots[0, k]]
        buf[slots[0, k]] = tmp[k]
