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

``method="tclb"`` (an ablation): the paper's own code's rule. Every particle whose centre lies
within R + √3 of a node takes part there, whatever its ε. u_s is the plain mean of their
velocities, and each of them gets the node's whole F_n, so Σ_particles F_p ≥ Σ_nodes F_n
(:func:`_scatter_tclb`). ``method="tclb_split"`` (an ablation of that ablation): the same reach
and solid velocity, the force split by ``share_p = ε_p / Σ ε_q`` as in "linear", so it is
counted once: what is left of the paper's code's rule without its force count.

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

from ..errors import ParameterError
from ..lbm.psm import EPS_METHODS, visit_radius, weighting_code
from .map_kernels import (  # noqa: F401  (the kernels, re-exported)
    _irange, _wrap, _segments, _build, _expand, _near_flags, _sum_eps,
    _scatter_own, _scatter_shared, _scatter_all, _scatter_tclb, _gather, _gather_clear, _clear,
    _clear_fields)

METHODS = EPS_METHODS
#: the methods with the paper's code's reach and plain-mean solid velocity (:func:`_scatter_tclb`)
TCLB_METHODS = ("tclb", "tclb_split")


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
    Σε workspace. None = all near. ``method``: the :data:`METHODS` code it was built with (2,
    "tclb": the paper's code's sharing rule at scatter, :func:`_scatter_tclb`).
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
    method: int = 0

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
    if method in TCLB_METHODS:     # every particle takes part in the shared-node passes
        near = np.ones(n, dtype=np.uint8)
    else:
        near = _near_flags(pos, rad, METHODS[method], int(grid.ny), int(grid.nz), bool(grid.periodic_z))
    return NodeMap(*out, np.full(len(out[-1]), np.nan), int(grid.nz), bool(grid.periodic_z), near,
                   METHODS[method])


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
    """Dense-field side of the mapping for one grid, relaxation time ``tau`` and PSM weighting
    (``weighting`` "B2", the default, or "B1": :data:`solver.lbm.psm.WEIGHTINGS`).

    Holds the Σε workspace (flat, grid.size; zero except at nodes of ``near`` particles touched
    since the last :meth:`clear`). Dense arrays passed in (B, u_s, F_node) may be (nx, ny, nz[, 3]) with the
    component last, (3, nx, ny, nz) with it first, or their flat equivalents; C-contiguous.
    """

    def __init__(self, grid: NodeGrid, tau: float, weighting: str = "B2"):
        if not tau > 0.5:
            raise ParameterError("tau", f"must be > 0.5, got {tau}")
        self.grid = grid
        self.tau = float(tau)
        self.weighting = weighting
        self._weighting_code = weighting_code(weighting)
        self.eps_sum = np.zeros(grid.size)
        self._count = None         # particles per node, for the "tclb" rule (allocated on use)
        self._last = None          # the map of the last scatter (for solid_fraction)

    def scatter(self, nmap: NodeMap, vel_lu, omega_lu, B, u_s) -> None:
        """Write B and the ε-weighted solid velocity u_s = v_p + ω_p × (x − x_p) at every covered
        node; fill ``nmap.share``. (A map built with method "tclb" takes the paper's code's rule
        instead: :func:`_scatter_tclb`.) The workspace, B and u_s must be zero at the mapped nodes
        (fresh, or :meth:`clear` after the previous step).

        One compiled, serial call: Σε per node over the ``near`` particles, then the nodes each
        particle has to itself (plain stores), then the shared nodes (ε-weighted accumulation):
        bit-reproducible, and bit-identical to summing Σε over every particle."""
        n = nmap.n_particles
        vel = np.ascontiguousarray(vel_lu, dtype=np.float64).reshape(n, 3)
        omg = np.ascontiguousarray(omega_lu, dtype=np.float64).reshape(n, 3)
        Bf = _flat_scalar(B, self.grid, "B")
        usf, ns, cs = _flat_vector(u_s, self.grid, "u_s")
        if nmap.method in (METHODS["tclb"], METHODS["tclb_split"]):
            if self._count is None:
                self._count = np.zeros(self.grid.size)
            _scatter_tclb(*_segs(nmap), nmap.eps, nmap.nz, nmap.periodic_z, vel, omg, self.tau,
                          self._weighting_code, self.eps_sum, self._count, Bf, usf, ns, cs,
                          nmap.share, nmap.method == METHODS["tclb_split"])
        else:
            _scatter_all(*_segs(nmap), nmap.eps, nmap.nz, nmap.periodic_z, nmap.near, vel, omg,
                         self.tau, self._weighting_code, self.eps_sum, Bf, usf, ns, cs, nmap.share)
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
