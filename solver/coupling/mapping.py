"""Particles → lattice nodes for the partially saturated method (PSM), and back (docs/design.md §4.2).

Conventions (shared with ``solver.lbm`` and ``solver.dem``)
------------------------------------------------------------
- Axes: x wall-normal, y spanwise (periodic, ``ny`` nodes), z streamwise (``nz`` nodes; periodic for
  the fluid). Fluid arrays are indexed (x, y, z), z innermost; the flat node index is
  ``n = (i*ny + j)*nz + k``.
- Node (i, j, k) has its centre at lattice coordinates ``(i + 0.5 − o_x, j + 0.5, k + 0.5)``;
  ``o_x`` = number of solid layers below the lower recessed wall plane (which is at x = 0).
- Everything here is in lattice units (δx = 1, δt = 1, ρ_f = 1). Convert DEM state with
  :class:`solver.coupling.units.LatticeUnits` (positions ÷ δx, velocities × δt/δx, ω × δt) and the
  returned force/torque with ``force_to_si`` / ``torque_to_si``.

Solid fraction per node (:func:`solver.lbm.psm.eps_node`, the one definition)
------------------------------------------------------------------------------
``method="linear"`` (production): the linear distance approximation used by the paper's own
PSM code (TCLB) after Noble & Torczynski (1998),
``ε = clamp(R − 0.084/R + 0.5 − r, 0, 1)`` with r the node-centre–particle-centre distance and R the
radius (lattice units). The −0.084/R term makes the summed ε match the sphere volume on average.

``method="exact"`` (verification): the volume fraction of the node's unit cell inside the sphere,
by midpoint sub-sampling with ``n_sub³`` points per node (cells entirely inside/outside are
classified exactly without sampling).

Only each particle's bounding box is visited, and in it only the k-range of each (x, y) line that
can have ε > 0 (|dz| < √(r_out² − dx² − dy²), r_out = R + ½ − 0.084/R, or R + √3/2 for "exact"),
so the work is ∝ particles present, not the domain. The map is stored by line segments: per
segment the flat index of its first node, its length and the displacement of its first node from
the particle centre; per node only ε_p and the share. Consecutive k within a segment are
consecutive in memory (z innermost), so scatter, gather and clear stream through them. A segment
node with ε = 0 (wall nodes under ``solid_mask``, or cells of the "exact" method's superset that
miss the sphere) stays in the map with ε = 0 and share 0 and has no effect.

All loops are serial compiled code: the whole map costs O(entries), far less than entering a
parallel region right after the LBM's parallel kernel (measurements in docs/perf-notes.md). Particles flagged not ``near`` (no
other particle's node ball within reach, :func:`_near_flags`) own all their nodes: their Σε is
their own ε, so they skip the Σε workspace (bit-identical to summing it).

y always wraps; z wraps when ``grid.periodic_z`` (the fluid is periodic in z, so the part of a
particle near the outlet that sticks out past z = l covers the inlet nodes it would in the
periodic fluid); x is clipped to the grid.

Sharing a node
--------------
Where particles p, q, … cover one node: ε_node = min(Σ ε_p, 1); the solid velocity given to the LBM
is the ε-weighted mean ``u_s = Σ ε_p u_s,p / Σ ε_p``; the LBM's per-node momentum exchange F_n is
split back with ``share_p = ε_p / Σ ε_q`` (uncapped sum, so shares at a node add to exactly 1 and
Σ_particles F_p = Σ_covered nodes F_n). Torque about each particle's centre uses the node centre's
minimum-image displacement from that centre.

Typical step (the join), with ``fluid = solver.lbm.fluid.Fluid(..., psm=True)`` whose ``B``
(nx, ny, nz), ``us`` and ``force`` (3, nx, ny, nz) are taken in place::

    m = build_node_map(pos_lu, R_lu, grid, solid_mask=cell.solid)
    coupler.scatter(m, vel_lu, omega_lu, fluid.B, fluid.us)
    # set the PSM line flags for m.lines(grid) (and drop them on the previous step's lines)
    fluid.step()
    F_lu, T_lu = coupler.gather(m, fluid.force)
    coupler.clear(m, fluid.B, fluid.us)      # before the next build
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from ..errors import ParameterError
from ..lbm.psm import EPS_METHODS, b_weight, eps_node, visit_radius

METHODS = EPS_METHODS


@dataclass(frozen=True)
class NodeGrid:
    """The fluid lattice as the mapping sees it.

    ``nx, ny, nz``: nodes per axis (x includes the solid wall layers); ``o_x``: solid layers below
    the lower recessed plane (node i's centre is at x = i + 0.5 − o_x); ``periodic_z``: wrap z.
    """

    nx: int
    ny: int
    nz: int
    o_x: int = 0
    periodic_z: bool = True

    @property
    def shape(self) -> tuple[int, int, int]:
        return (self.nx, self.ny, self.nz)

    @property
    def size(self) -> int:
        return self.nx * self.ny * self.nz

    def node_centres(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """1-D coordinates (lattice units) of the node centres along x, y, z."""
        return (np.arange(self.nx) + 0.5 - self.o_x, np.arange(self.ny) + 0.5,
                np.arange(self.nz) + 0.5)


@dataclass
class NodeMap:
    """Sparse per-particle node lists, stored as line segments along z.

    Particle p owns entries ``offsets[p]:offsets[p+1]`` and segments ``seg_ptr[p]:seg_ptr[p+1]``.
    Segment s: ``seg_base[s]`` = (i*ny + j)*nz (flat index of its line), ``seg_k0[s]`` = first k
    (unwrapped: may be < 0 or ≥ nz when z wraps), ``seg_len[s]`` nodes, entries from
    ``seg_start[s]``, ``seg_d[s]`` = (dx, dy, dz) of its first node from the particle centre
    (lattice units, minimum image). ``eps``: the particle's own ε per entry (≥ 0); ``share``:
    ε_p/Σ_q ε_q at the node (0 where Σε = 0), filled by :meth:`Coupler.scatter` (NaN before).
    ``near`` (uint8 per particle): 1 where another particle's node set may overlap this one's
    (centres within the sum of their visiting radii); the others own all their nodes and skip the
    Σε workspace. None = all near.
    """

    offsets: np.ndarray
    seg_ptr: np.ndarray
    seg_base: np.ndarray
    seg_k0: np.ndarray
    seg_len: np.ndarray
    seg_start: np.ndarray
    seg_d: np.ndarray
    eps: np.ndarray
    share: np.ndarray
    nz: int
    periodic_z: bool
    near: np.ndarray | None = None

    def __post_init__(self):
        if self.near is None:
            self.near = np.ones(len(self.offsets) - 1, dtype=np.uint8)

    @property
    def n_particles(self) -> int:
        return len(self.offsets) - 1

    @property
    def n_entries(self) -> int:
        return len(self.eps)

    @property
    def node(self) -> np.ndarray:
        """Flat node index per entry (computed on demand)."""
        node, _ = _expand(self.seg_base, self.seg_k0, self.seg_len, self.seg_start, self.seg_d,
                          self.nz, self.periodic_z, self.n_entries)
        return node

    @property
    def rel(self) -> np.ndarray:
        """(n_entries, 3) node centre − particle centre (computed on demand)."""
        _, rel = _expand(self.seg_base, self.seg_k0, self.seg_len, self.seg_start, self.seg_d,
                         self.nz, self.periodic_z, self.n_entries)
        return rel

    def lines(self, grid: NodeGrid) -> np.ndarray:
        """Sorted unique (x, y) line indices ``i*ny + j`` holding a mapped node (for the LBM's
        per-line PSM flag, ``flags[i*ny + j]``)."""
        return np.unique(self.seg_base // grid.nz)

    def solid_volume(self) -> np.ndarray:
        """Σ_nodes ε_p per particle (lattice volume units), before any capping at shared nodes."""
        return np.add.reduceat(self.eps, self.offsets[:-1]) if self.n_entries else \
            np.zeros(self.n_particles)


# ------------------------------------------------------------------------------------------
# kernels
# ------------------------------------------------------------------------------------------
@njit(cache=True)
def _irange(c, R, off, n, wrap):
    """Index range [lo, hi] of node centres (i + 0.5 − off) within c ± (R + 1); clipped if not wrap."""
    lo = int(np.ceil(c - R - 1.5 + off))
    hi = int(np.floor(c + R + 0.5 + off))
    if not wrap:
        if lo < 0:
            lo = 0
        if hi > n - 1:
            hi = n - 1
    return lo, hi


@njit(cache=True)
def _wrap(i, n):
    r = i % n
    if r < 0:
        r += n
    return r


@njit(cache=True)
def _segments(p, pos, rad, nx, ny, nz, ox, pz, method, write, s0, e0,
              seg_base, seg_k0, seg_len, seg_start, seg_d):
    """Count (write=False) or write (from segment s0 / entry e0) particle p's line segments.
    Returns (n_segments, n_entries). O(lines), no per-node work."""
    cx = pos[p, 0]
    cy = pos[p, 1]
    cz = pos[p, 2]
    R = rad[p]
    r_out = visit_radius(R, method)
    r_out2 = r_out * r_out
    ilo, ihi = _irange(cx, R, ox, nx, False)
    jlo, jhi = _irange(cy, R, 0.0, ny, True)
    ns = 0
    ne = 0
    for i in range(ilo, ihi + 1):
        dx = i + 0.5 - ox - cx
        for jj in range(jlo, jhi + 1):
            dy = jj + 0.5 - cy
            rem = r_out2 - dx * dx - dy * dy
            if rem <= 0.0:
                continue
            hw = np.sqrt(rem)
            klo = int(np.ceil(cz - 0.5 - hw))
            khi = int(np.floor(cz - 0.5 + hw))
            if not pz:
                if klo < 0:
                    klo = 0
                if khi > nz - 1:
                    khi = nz - 1
            if khi < klo:
                continue
            if write:
                s = s0 + ns
                seg_base[s] = (i * ny + _wrap(jj, ny)) * nz
                seg_k0[s] = klo
                seg_len[s] = khi - klo + 1
                seg_start[s] = e0 + ne
                seg_d[s, 0] = dx
                seg_d[s, 1] = dy
                seg_d[s, 2] = klo + 0.5 - cz
            ns += 1
            ne += khi - klo + 1
    return ns, ne


@njit(cache=True)
def _build(pos, rad, nx, ny, nz, ox, pz, method, nsub, mask, use_mask, wall_lines):
    """Serial on purpose: the whole build is O(entries), cheaper than a parallel region entered
    right after the LBM's parallel kernel (its worker threads have to be rescheduled;
    docs/perf-notes.md); see ``Coupler``."""
    n = pos.shape[0]
    nseg = np.zeros(n, dtype=np.int64)
    nent = np.zeros(n, dtype=np.int64)
    di = np.zeros(1, dtype=np.int64)
    dd = np.zeros((1, 3))
    for p in range(n):
        a, b = _segments(p, pos, rad, nx, ny, nz, ox, pz, method, False, 0, 0, di, di, di, di, dd)
        nseg[p] = a
        nent[p] = b
    seg_ptr = np.zeros(n + 1, dtype=np.int64)
    offsets = np.zeros(n + 1, dtype=np.int64)
    for p in range(n):
        seg_ptr[p + 1] = seg_ptr[p] + nseg[p]
        offsets[p + 1] = offsets[p] + nent[p]
    S = seg_ptr[n]
    seg_base = np.empty(S, dtype=np.int64)
    seg_k0 = np.empty(S, dtype=np.int64)
    seg_len = np.empty(S, dtype=np.int64)
    seg_start = np.empty(S, dtype=np.int64)
    seg_d = np.empty((S, 3))
    eps = np.empty(offsets[n])
    for p in range(n):
        _segments(p, pos, rad, nx, ny, nz, ox, pz, method, True, seg_ptr[p], offsets[p],
                  seg_base, seg_k0, seg_len, seg_start, seg_d)
        R = rad[p]
        for s in range(seg_ptr[p], seg_ptr[p + 1]):
            dx = seg_d[s, 0]
            dy = seg_d[s, 1]
            dz0 = seg_d[s, 2]
            e0 = seg_start[s]
            base = seg_base[s]
            k0 = seg_k0[s]
            walls = use_mask and wall_lines[base // nz] != 0
            for q in range(seg_len[s]):
                e = eps_node(dx, dy, dz0 + q, R, method, nsub)
                if walls:
                    k = k0 + q
                    if pz:
                        k = _wrap(k, nz)
                    if mask[base + k]:
                        e = 0.0
                eps[e0 + q] = e
    return offsets, seg_ptr, seg_base, seg_k0, seg_len, seg_start, seg_d, eps


@njit(cache=True)
def _expand(seg_base, seg_k0, seg_len, seg_start, seg_d, nz, pz, nnz):
    node = np.empty(nnz, dtype=np.int64)
    rel = np.empty((nnz, 3))
    for s in range(seg_base.shape[0]):
        for q in range(seg_len[s]):
            e = seg_start[s] + q
            k = seg_k0[s] + q
            if pz:
                k = _wrap(k, nz)
            node[e] = seg_base[s] + k
            rel[e, 0] = seg_d[s, 0]
            rel[e, 1] = seg_d[s, 1]
            rel[e, 2] = seg_d[s, 2] + q
    return node, rel


@njit(cache=True)
def _near_flags(pos, rad, method, ny, nz, pz):
    """near[p] = 1 if particle p's node set can overlap another particle's: centre distance
    (minimum image in y, and in z when it wraps) ≤ r_out,p + r_out,q, with r_out the radius of
    the node-centre ball that ``_segments`` visits (a node with ε_p > 0 lies within it).
    Sweep over the particles sorted by z: O(n log n + pairs within one z-slab), no per-node work.
    Conservative (a tiny margin): a false "near" only costs the Σε workspace path."""
    n = pos.shape[0]
    near = np.zeros(n, dtype=np.uint8)
    if n < 2:
        return near
    ro = np.empty(n)
    rmax = 0.0
    for p in range(n):
        R = rad[p]
        ro[p] = visit_radius(R, method)
        if ro[p] > rmax:
            rmax = ro[p]
    zc = np.empty(n)
    for p in range(n):
        zc[p] = pos[p, 2] - nz * np.floor(pos[p, 2] / nz) if pz else pos[p, 2]
    order = np.argsort(zc)
    reach = 2.0 * rmax + 1e-9
    for a in range(n):
        p = order[a]
        for b in range(1, n):
            c = a + b
            if c >= n:
                if not pz:
                    break
                c -= n
                dzs = zc[order[c]] + nz - zc[p]
            else:
                dzs = zc[order[c]] - zc[p]
            if dzs > reach:
                break
            q = order[c]
            dx = pos[p, 0] - pos[q, 0]
            dy = pos[p, 1] - pos[q, 1]
            dy -= ny * np.floor(dy / ny + 0.5)
            dz = pos[p, 2] - pos[q, 2]
            if pz:
                dz -= nz * np.floor(dz / nz + 0.5)
            lim = (ro[p] + ro[q]) * (1.0 + 1e-12) + 1e-9
            if dx * dx + dy * dy + dz * dz <= lim * lim:
                near[p] = 1
                near[q] = 1
    return near


@njit(cache=True)
def _sum_eps(seg_ptr, seg_base, seg_k0, seg_len, seg_start, eps, nz, pz, near, eps_field):
    """Σε per node over the particles flagged ``near`` (serial: shared nodes would race). The
    others cover nodes no other particle covers: their Σε is their own ε."""
    n = seg_ptr.shape[0] - 1
    for p in range(n):
        if not near[p]:
            continue
        for s in range(seg_ptr[p], seg_ptr[p + 1]):
            base = seg_base[s]
            k0 = seg_k0[s]
            e0 = seg_start[s]
            L = seg_len[s]
            if pz and (k0 < 0 or k0 + L > nz):
                for q in range(L):
                    eps_field[base + _wrap(k0 + q, nz)] += eps[e0 + q]
            else:
                for q in range(L):
                    eps_field[base + k0 + q] += eps[e0 + q]


@njit(cache=True)
def _scatter_own(seg_ptr, seg_base, seg_k0, seg_len, seg_start, seg_d, eps, nz, pz, near,
                 vel, omg, tau, eps_field, B, us, ns, cs, share):
    """Shares for every entry; B and u_s (plain stores) at the nodes a particle has to itself
    (share exactly 1). Such a node belongs to exactly one particle, so the order does not matter
    (serial on purpose, see ``_build``). Σε at a node is read from the workspace for ``near``
    particles and is the particle's own ε otherwise (the same number: 0 + ε = ε, ε/ε = 1).
    Shared nodes (0 < share < 1) are left to ``_scatter_shared``."""
    n = seg_ptr.shape[0] - 1
    for p in range(n):
        vx = vel[p, 0]
        vy = vel[p, 1]
        vz = vel[p, 2]
        wx = omg[p, 0]
        wy = omg[p, 1]
        wz = omg[p, 2]
        shared_ok = near[p] != 0
        for s in range(seg_ptr[p], seg_ptr[p + 1]):
            base = seg_base[s]
            k0 = seg_k0[s]
            e0 = seg_start[s]
            rx = seg_d[s, 0]
            ry = seg_d[s, 1]
            rz0 = seg_d[s, 2]
            wrap = pz and (k0 < 0 or k0 + seg_len[s] > nz)
            # along the segment only rz changes: u_s = v + ω × r is linear in q
            ux0 = vx + wy * rz0 - wz * ry
            uy0 = vy + wz * rx - wx * rz0
            uz = vz + wx * ry - wy * rx
            for q in range(seg_len[s]):
                m = base + (_wrap(k0 + q, nz) if wrap else k0 + q)
                ep = eps[e0 + q]
                es = eps_field[m] if shared_ok else ep
                sh = ep / es if es > 0.0 else 0.0
                share[e0 + q] = sh
                if sh == 1.0:
                    us[m * ns] = ux0 + wy * q
                    us[m * ns + cs] = uy0 - wx * q
                    us[m * ns + 2 * cs] = uz
                    ec = es if es < 1.0 else 1.0
                    B[m] = b_weight(ec, tau)


@njit(cache=True)
def _scatter_shared(seg_ptr, seg_base, seg_k0, seg_len, seg_start, seg_d, eps, nz, pz, near,
                    vel, omg, tau, eps_field, B, us, ns, cs, share):
    """Serial pass over the shared entries (0 ≤ share < 1 at a node with Σε > 0; only ``near``
    particles have any): u_s += share·(v + ω × r), B = B(min(Σε, 1)) — the ε-weighted mean
    solid velocity."""
    n = seg_ptr.shape[0] - 1
    for p in range(n):
        if not near[p]:
            continue
        for s in range(seg_ptr[p], seg_ptr[p + 1]):
            e0 = seg_start[s]
            L = seg_len[s]
            hit = False
            for q in range(L):
                if share[e0 + q] < 1.0:
                    hit = True
                    break
            if not hit:
                continue
            base = seg_base[s]
            k0 = seg_k0[s]
            rx = seg_d[s, 0]
            ry = seg_d[s, 1]
            rz0 = seg_d[s, 2]
            wrap = pz and (k0 < 0 or k0 + L > nz)
            for q in range(L):
                sh = share[e0 + q]
                if sh == 1.0:
                    continue
                m = base + (_wrap(k0 + q, nz) if wrap else k0 + q)
                es = eps_field[m]
                if es <= 0.0:
                    continue
                rz = rz0 + q
                us[m * ns] += sh * (vel[p, 0] + omg[p, 1] * rz - omg[p, 2] * ry)
                us[m * ns + cs] += sh * (vel[p, 1] + omg[p, 2] * rx - omg[p, 0] * rz)
                us[m * ns + 2 * cs] += sh * (vel[p, 2] + omg[p, 0] * ry - omg[p, 1] * rx)
                ec = es if es < 1.0 else 1.0
                B[m] = b_weight(ec, tau)


@njit(cache=True)
def _scatter_all(seg_ptr, seg_base, seg_k0, seg_len, seg_start, seg_d, eps, nz, pz, near,
                 vel, omg, tau, eps_field, B, us, ns, cs, share):
    """Σε per node (near particles), then the single-owner nodes, then the shared ones."""
    _sum_eps(seg_ptr, seg_base, seg_k0, seg_len, seg_start, eps, nz, pz, near, eps_field)
    _scatter_own(seg_ptr, seg_base, seg_k0, seg_len, seg_start, seg_d, eps, nz, pz, near,
                 vel, omg, tau, eps_field, B, us, ns, cs, share)
    _scatter_shared(seg_ptr, seg_base, seg_k0, seg_len, seg_start, seg_d, eps, nz, pz, near,
                    vel, omg, tau, eps_field, B, us, ns, cs, share)


@njit(cache=True)
def _gather(seg_ptr, seg_base, seg_k0, seg_len, seg_start, seg_d, w, nz, pz, F, ns, cs):
    """Per particle Σ w·F and Σ w·(r × F) over its nodes (entries with w = 0 are not read)."""
    n = seg_ptr.shape[0] - 1
    force = np.zeros((n, 3))
    torque = np.zeros((n, 3))
    for p in range(n):
        fx = 0.0
        fy = 0.0
        fz = 0.0
        tx = 0.0
        ty = 0.0
        tz = 0.0
        for s in range(seg_ptr[p], seg_ptr[p + 1]):
            base = seg_base[s]
            k0 = seg_k0[s]
            e0 = seg_start[s]
            rx = seg_d[s, 0]
            ry = seg_d[s, 1]
            rz0 = seg_d[s, 2]
            wrap = pz and (k0 < 0 or k0 + seg_len[s] > nz)
            for q in range(seg_len[s]):
                sh = w[e0 + q]
                if sh == 0.0:          # ε = 0 entry: B = 0 there, the LBM's F is not valid
                    continue
                m = base + (_wrap(k0 + q, nz) if wrap else k0 + q)
                gx = sh * F[m * ns]
                gy = sh * F[m * ns + cs]
                gz = sh * F[m * ns + 2 * cs]
                rz = rz0 + q
                fx += gx
                fy += gy
                fz += gz
                tx += ry * gz - rz * gy
                ty += rz * gx - rx * gz
                tz += rx * gy - ry * gx
        force[p, 0] = fx
        force[p, 1] = fy
        force[p, 2] = fz
        torque[p, 0] = tx
        torque[p, 1] = ty
        torque[p, 2] = tz
    return force, torque


@njit(cache=True)
def _gather_clear(seg_ptr, seg_base, seg_k0, seg_len, seg_start, seg_d, w, nz, pz, F, ns, cs,
                  near, eps_field, B, us):
    """:func:`_gather` (same arithmetic, same order: the same bits) and :func:`_clear_fields` in
    one pass over the mapped nodes. Right after the LBM step every one of these nodes is out of
    cache (the step streamed the whole lattice through it); one pass fetches its F, B and u_s
    lines together instead of in two separate passes."""
    n = seg_ptr.shape[0] - 1
    force = np.zeros((n, 3))
    torque = np.zeros((n, 3))
    for p in range(n):
        clr = near[p] != 0
        fx = 0.0
        fy = 0.0
        fz = 0.0
        tx = 0.0
        ty = 0.0
        tz = 0.0
        for s in range(seg_ptr[p], seg_ptr[p + 1]):
            base = seg_base[s]
            k0 = seg_k0[s]
            e0 = seg_start[s]
            rx = seg_d[s, 0]
            ry = seg_d[s, 1]
            rz0 = seg_d[s, 2]
            wrap = pz and (k0 < 0 or k0 + seg_len[s] > nz)
            for q in range(seg_len[s]):
                m = base + (_wrap(k0 + q, nz) if wrap else k0 + q)
                if clr:
                    eps_field[m] = 0.0
                B[m] = 0.0
                us[m * ns] = 0.0
                us[m * ns + cs] = 0.0
                us[m * ns + 2 * cs] = 0.0
                sh = w[e0 + q]
                if sh == 0.0:          # ε = 0 entry: B = 0 there, the LBM's F is not valid
                    continue
                gx = sh * F[m * ns]
                gy = sh * F[m * ns + cs]
                gz = sh * F[m * ns + 2 * cs]
                rz = rz0 + q
                fx += gx
                fy += gy
                fz += gz
                tx += ry * gz - rz * gy
                ty += rz * gx - rx * gz
                tz += rx * gy - ry * gx
        force[p, 0] = fx
        force[p, 1] = fy
        force[p, 2] = fz
        torque[p, 0] = tx
        torque[p, 1] = ty
        torque[p, 2] = tz
    return force, torque


@njit(cache=True)
def _clear(seg_base, seg_k0, seg_len, nz, pz, arr, ns, cs, ncomp):
    """Zero ``ncomp`` components (stride cs) of arr at every mapped node (node stride ns)."""
    for s in range(seg_base.shape[0]):
        base = seg_base[s]
        k0 = seg_k0[s]
        L = seg_len[s]
        wrap = pz and (k0 < 0 or k0 + L > nz)
        for q in range(L):
            m = base + (_wrap(k0 + q, nz) if wrap else k0 + q)
            for c in range(ncomp):
                arr[m * ns + c * cs] = 0.0


@njit(cache=True)
def _clear_fields(seg_ptr, seg_base, seg_k0, seg_len, nz, pz, near, eps_field, B, us, ns, cs):
    """One pass over the mapped nodes zeroing B and the 3 components of u_s, and Σε where a
    ``near`` particle put it (the others never write the workspace)."""
    n = seg_ptr.shape[0] - 1
    for p in range(n):
        clr = near[p] != 0
        for s in range(seg_ptr[p], seg_ptr[p + 1]):
            base = seg_base[s]
            k0 = seg_k0[s]
            L = seg_len[s]
            wrap = pz and (k0 < 0 or k0 + L > nz)
            for q in range(L):
                m = base + (_wrap(k0 + q, nz) if wrap else k0 + q)
                if clr:
                    eps_field[m] = 0.0
                B[m] = 0.0
                us[m * ns] = 0.0
                us[m * ns + cs] = 0.0
                us[m * ns + 2 * cs] = 0.0


# ------------------------------------------------------------------------------------------
# public API
# ------------------------------------------------------------------------------------------
def wall_lines_of(solid_mask, grid: NodeGrid) -> np.ndarray:
    """Per (x, y) line (index i*ny + j), 1 if the line holds a wall node of ``solid_mask``: the
    lines on which :func:`build_node_map` has to look at the mask at all."""
    mask = np.asarray(solid_mask).reshape(grid.nx * grid.ny, grid.nz)
    return np.ascontiguousarray(mask.any(axis=1), dtype=np.uint8)


def build_node_map(pos_lu, radius_lu, grid: NodeGrid, *, method: str = "linear", n_sub: int = 8,
                   solid_mask=None, wall_lines=None) -> NodeMap:
    """Per-particle node lists (line segments) with each particle's own ε.

    ``pos_lu`` (n, 3): centres in lattice units (lower recessed plane at x = 0; y may lie outside
    [0, ny), it wraps). ``radius_lu``: scalar or (n,). ``method``: "linear" or "exact"
    (``n_sub``³ sub-points per node). ``solid_mask`` (optional, grid.shape or flat, truthy = wall
    node): such nodes get ε = 0 (the LBM does no PSM work on wall nodes). ``wall_lines``: that
    mask's :func:`wall_lines_of`, precomputed by a caller that maps every step (else computed
    here); the mask is read only on those lines.
    """
    if method not in METHODS:
        raise ParameterError("coupling.mapping", f"method must be one of {sorted(METHODS)}, got {method!r}")
    pos = np.ascontiguousarray(pos_lu, dtype=np.float64).reshape(-1, 3)
    n = pos.shape[0]
    rad = np.ascontiguousarray(np.broadcast_to(np.asarray(radius_lu, dtype=np.float64), (n,)))
    if n and not (np.all(np.isfinite(pos)) and np.all(np.isfinite(rad)) and np.all(rad > 0.5)):
        raise ParameterError("coupling.mapping", "positions must be finite and radii > 0.5 δx")
    if int(n_sub) < 1:
        raise ParameterError("coupling.n_sub", f"must be ≥ 1, got {n_sub}")
    if n:
        # a wrapped axis must be at least one visiting diameter long, or a line would meet the
        # same particle twice (two node centres one period apart both within r_out)
        span = 2.0 * float(visit_radius(float(rad.max()), METHODS[method]))
        if grid.ny <= span:
            raise ParameterError("h", f"ny = {grid.ny} nodes is too small for particles of radius "
                                      f"{rad.max():g} δx (need > {span:g} for the periodic mapping)")
        if grid.periodic_z and grid.nz <= span:
            raise ParameterError("l", f"nz = {grid.nz} nodes is too small for particles of radius "
                                      f"{rad.max():g} δx (need > {span:g})")
    if solid_mask is None:
        mask, use_mask, wl = np.zeros(1, dtype=np.uint8), False, np.zeros(1, dtype=np.uint8)
    else:
        mask = np.ascontiguousarray(solid_mask).reshape(-1).astype(np.uint8, copy=False)
        if mask.size != grid.size:
            raise ParameterError("coupling.solid_mask", f"has {mask.size} nodes, grid has {grid.size}")
        use_mask = True
        wl = wall_lines_of(mask, grid) if wall_lines is None else wall_lines
        if wl.shape != (grid.nx * grid.ny,) or wl.dtype != np.uint8:
            raise ParameterError("coupling.wall_lines", f"must be uint8 of shape ({grid.nx * grid.ny},)")
    out = _build(pos, rad, int(grid.nx), int(grid.ny), int(grid.nz), float(grid.o_x),
                 bool(grid.periodic_z), METHODS[method], int(n_sub), mask, use_mask, wl)
    near = _near_flags(pos, rad, METHODS[method], int(grid.ny), int(grid.nz), bool(grid.periodic_z))
    return NodeMap(*out, np.full(len(out[-1]), np.nan), int(grid.nz), bool(grid.periodic_z), near)


def _flat_scalar(arr, grid: NodeGrid, name: str):
    if not isinstance(arr, np.ndarray) or arr.size != grid.size or arr.shape not in (grid.shape, (grid.size,)):
        raise ParameterError(name, f"must be an ndarray of shape {grid.shape} or ({grid.size},)")
    if not arr.flags.c_contiguous or arr.dtype not in (np.float64, np.float32):
        raise ParameterError(name, "must be C-contiguous float64 or float32 (written in place)")
    return arr.reshape(-1)


def _flat_vector(arr, grid: NodeGrid, name: str):
    """Flat view + (node stride, component stride) for (…, 3) or (3, …) node layouts."""
    N = grid.size
    if not isinstance(arr, np.ndarray) or not arr.flags.c_contiguous or arr.dtype not in (np.float64, np.float32):
        raise ParameterError(name, "must be a C-contiguous float64/float32 ndarray (written in place)")
    if arr.shape in (grid.shape + (3,), (N, 3)):
        return arr.reshape(-1), 3, 1
    if arr.shape in ((3,) + grid.shape, (3, N)):
        return arr.reshape(-1), 1, N
    raise ParameterError(name, f"shape {arr.shape} is not {grid.shape + (3,)}, {(3,) + grid.shape}, "
                               f"({N}, 3) or (3, {N})")


def _segs(m: NodeMap):
    return m.seg_ptr, m.seg_base, m.seg_k0, m.seg_len, m.seg_start, m.seg_d


class Coupler:
    """Dense-field side of the mapping for one grid and relaxation time ``tau``.

    Holds the Σε workspace (flat, grid.size; zero except at nodes of ``near`` particles touched
    since the last :meth:`clear`). Dense arrays passed in (B, u_s, F_node) may be (nx, ny, nz[, 3]) with the
    component last, (3, nx, ny, nz) with it first, or their flat equivalents; C-contiguous.
    """

    def __init__(self, grid: NodeGrid, tau: float):
        if not tau > 0.5:
            raise ParameterError("tau", f"must be > 0.5, got {tau}")
        self.grid = grid
        self.tau = float(tau)
        self.eps_sum = np.zeros(grid.size)
        self._last = None          # the map of the last scatter (for solid_fraction)

    def scatter(self, nmap: NodeMap, vel_lu, omega_lu, B, u_s) -> None:
        """Write B and the ε-weighted solid velocity u_s = v_p + ω_p × (x − x_p) at every covered
        node; fill ``nmap.share``. The workspace, B and u_s must be zero at the mapped nodes
        (fresh, or :meth:`clear` after the previous step).

        One compiled, serial call: Σε per node over the ``near`` particles, then the nodes each
        particle has to itself (plain stores), then the shared nodes (ε-weighted accumulation):
        bit-reproducible, and bit-identical to summing Σε over every particle."""
        n = nmap.n_particles
        vel = np.ascontiguousarray(vel_lu, dtype=np.float64).reshape(n, 3)
        omg = np.ascontiguousarray(omega_lu, dtype=np.float64).reshape(n, 3)
        Bf = _flat_scalar(B, self.grid, "B")
        usf, ns, cs = _flat_vector(u_s, self.grid, "u_s")
        _scatter_all(*_segs(nmap), nmap.eps, nmap.nz, nmap.periodic_z, nmap.near, vel, omg,
                     self.tau, self.eps_sum, Bf, usf, ns, cs, nmap.share)
        self._last = nmap

    def gather(self, nmap: NodeMap, F_node) -> tuple[np.ndarray, np.ndarray]:
        """Hydrodynamic force and torque (about each centre) per particle, lattice units, (n, 3)
        each: Σ_nodes share · F_node and Σ share · (x_node − x_p) × F_node. ``F_node`` is the LBM's
        per-node momentum exchange (force on the solid)."""
        Ff, ns, cs = _flat_vector(F_node, self.grid, "F_node")
        if nmap.n_entries and np.isnan(nmap.share[0]):
            raise ParameterError("coupling", "gather() before scatter(): shares are not set")
        return _gather(*_segs(nmap), nmap.share, nmap.nz, nmap.periodic_z, Ff, ns, cs)

    def gather_and_clear(self, nmap: NodeMap, F_node, B, u_s) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`gather` and then :meth:`clear` of (B, u_s) and the workspace, in one pass (the
        same force and torque bits as ``gather``). For the step's end: B and u_s are zero at the
        map's nodes afterwards, and :meth:`solid_fraction` still gives this map's ε."""
        Ff, ns, cs = _flat_vector(F_node, self.grid, "F_node")
        if nmap.n_entries and np.isnan(nmap.share[0]):
            raise ParameterError("coupling", "gather() before scatter(): shares are not set")
        usf, uns, ucs = _flat_vector(u_s, self.grid, "u_s")
        if (uns, ucs) != (ns, cs):
            raise ParameterError("u_s", "must have the layout of F_node (component first or last)")
        return _gather_clear(*_segs(nmap), nmap.share, nmap.nz, nmap.periodic_z, Ff, ns, cs,
                             nmap.near, self.eps_sum, _flat_scalar(B, self.grid, "B"), usf)

    def local_fluid_velocity(self, nmap: NodeMap, u) -> np.ndarray:
        """ε-weighted mean of a node field ``u`` (e.g. the fluid velocity, lattice units) over each
        particle's nodes, (n, 3): the "local fluid velocity" a new particle starts with. Use a map
        built for the new particles only, before they are scattered into the fluid."""
        uf, ns, cs = _flat_vector(u, self.grid, "u")
        vol = nmap.solid_volume()
        owner = np.repeat(np.arange(nmap.n_particles), np.diff(nmap.offsets))
        w = nmap.eps / np.where(vol > 0, vol, 1.0)[owner]
        mean, _ = _gather(*_segs(nmap), w, nmap.nz, nmap.periodic_z, uf, ns, cs)
        return mean

    def clear(self, nmap: NodeMap, *arrays) -> None:
        """Zero the workspace and each given dense array (scalar or 3-vector) at nmap's nodes."""
        segs = (nmap.seg_base, nmap.seg_k0, nmap.seg_len, nmap.nz, nmap.periodic_z)
        if self._last is nmap:
            self._last = None
        if (len(arrays) == 2 and arrays[0].size == self.grid.size
                and arrays[1].size == 3 * self.grid.size):     # the step's (B, u_s): one pass
            usf, ns, cs = _flat_vector(arrays[1], self.grid, "u_s")
            _clear_fields(nmap.seg_ptr, *segs, nmap.near, self.eps_sum,
                          _flat_scalar(arrays[0], self.grid, "B"), usf, ns, cs)
            return
        _clear(*segs, self.eps_sum, 1, 0, 1)
        for a in arrays:
            if a.size == self.grid.size:
                _clear(*segs, _flat_scalar(a, self.grid, "array"), 1, 0, 1)
            else:
                f, ns, cs = _flat_vector(a, self.grid, "array")
                _clear(*segs, f, ns, cs, 3)

    def forget(self, nmap: NodeMap) -> None:
        """``nmap`` is no longer the last map (after :meth:`gather_and_clear` has cleared it)."""
        if self._last is nmap:
            self._last = None

    def solid_fraction(self) -> np.ndarray:
        """Dense ε = min(Σε, 1), shape grid.shape, of the last scattered map (a new array, summed
        from the map; zero after that map's :meth:`clear`)."""
        out = np.zeros(self.grid.size)
        if self._last is not None:
            np.add.at(out, self._last.node, self._last.eps)
        return np.minimum(out, 1.0).reshape(self.grid.shape)


def solid_fraction_field(pos_lu, radius_lu, grid: NodeGrid, *, method: str = "linear",
                         n_sub: int = 8) -> np.ndarray:
    """Dense ε = min(Σ_p ε_p, 1) on the grid (verification and output helper)."""
    m = build_node_map(pos_lu, radius_lu, grid, method=method, n_sub=n_sub)
    out = np.zeros(grid.size)
    np.add.at(out, m.node, m.eps)
    return np.minimum(out, 1.0).reshape(grid.shape)
