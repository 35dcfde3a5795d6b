"""The fluid state: D3Q19 populations, walls, PSM fields, and the time step.

Conventions (see :mod:`solver.lbm.geometry` for the coordinate frame):

* arrays indexed (x, y, z) = (wall-normal, spanwise, streamwise), z innermost;
* ``Fluid.f`` is a tuple of 19 C-contiguous (nx, ny, nz) arrays (one per population, padded apart
  in one buffer so they never share a 4 KiB offset); float64 stores f_i, float32 stores f_i − w_i;
* ``solid`` (uint8, (nx, ny, nz)): wall solid nodes (halfway bounce-back, no work), fixed at
  construction (the wall links are built from it); their population slots hold ghost copies;
* ``skip_wall_nodes`` (default True): False updates wall solid nodes like fluid on lines without
  PSM nodes — the same fluid result, for timing what skipping them saves;
* PSM seam: ``B`` (float64 (nx, ny, nz)) weighting, ``us`` (float64 (3, nx, ny, nz)) solid
  velocity, ``force`` (float64 (3, nx, ny, nz)) per-node hydrodynamic force density on the solid,
  −B Σ_i Ω^s_i c_i (lattice units: mass δx/δt² per node), valid where B > 0 after each step;
* macroscopic fields: :meth:`Fluid.fields` → ρ (nx, ny, nz), u (3, nx, ny, nz) with
  u = (Σ f_i c_i + F/2)/ρ (Guo), lattice units; available after any step;
* body force: a uniform force density (Fx, Fy, Fz) (lattice units), normally (0, 0, G).

The AA pattern alternates even/odd steps; ``Fluid.parity`` tracks it.
"""
from __future__ import annotations

import contextlib
import math

import numpy as np
from numba import njit, prange

from solver.errors import ParameterError
from solver.lbm.lattice import C, W, OPP, Q, trt_tau_minus, CS2, TRT_MAGIC
from solver.lbm.lattice import viscosity_from_tau
from solver.lbm import kernels, kernels_sc3
from solver.lbm.psm import b_from_eps, weighting_code
from solver.lbm.flags import PSM
from solver.lbm.subgrid import InterpolatedWalls
from solver.lbm.line_runs import MAX_RUNS, _line_flags, _line_runs, _mark_psm_lines

MACH_MAX = 0.1
#: the PSM solid operators (Fluid's ``solid_operator``): NEBB (Noble & Torczynski 1998, the
#: paper's), superposition, SC3 (Owen et al. 2011); definitions in :mod:`solver.lbm.psm_node`
SOLID_OPERATORS = ("nebb", "superposition", "sc3")
#: default ``Fluid.psm_merge_gap``: a fluid run of at most this many nodes between two PSM runs
#: of a line goes through the PSM update with B = 0 (the fluid result to round-off, 1e-15; zero
#: force there). In a suspension a PSM line holds about 14 runs and the per-run loop overhead
#: costs as much as the PSM arithmetic: at φ̄ 0.2 in the paper cell the LBM phase fell 8–15 % at
#: 16 against 0, 8 in between (docs/perf-notes.md, "Coupled step at φ̄ 0.2").
PSM_MERGE_GAP = 16


@contextlib.contextmanager
def vectorising_compile():
    """Compile the fused kernels with a high LLVM inline threshold.

    With LLVM's default threshold the per-node functions (equilibrium, collision, forcing, PSM)
    stay out of line and the z loop cannot vectorise. The threshold is a process-wide LLVM
    option that can be set only once; it stays raised, which affects compile time only, never
    results. (The SLP vectoriser, off in Numba by default, stays off: docs/perf-notes.md.)
    """
    from solver import _llvm_options  # set at `import solver`, before anything compiles
    _llvm_options.apply()
    yield


def check_tau(tau: float, field: str = "tau"):
    """Refuse τ ≤ ½ (zero or negative viscosity, unstable)."""
    if not (np.isfinite(tau) and tau > 0.5):
        raise ParameterError(field, f"relaxation time τ must be > 0.5, got {tau}")


def check_mach(u_lu: float, field: str = "velocity"):
    """Refuse a target velocity with lattice Mach number |u|/c_s > 0.1 (lattice units)."""
    ma = abs(float(u_lu)) / math.sqrt(CS2)
    if not np.isfinite(ma) or ma > MACH_MAX:
        raise ParameterError(field, f"lattice Mach number {ma:.3g} of target velocity {u_lu:.3g} "
                                    f"exceeds {MACH_MAX} (lower the velocity or refine δt)")


def _alloc_populations(shape, dtype):
    n = int(np.prod(shape))
    item = np.dtype(dtype).itemsize
    # stride so that successive populations start 192 B apart modulo 4 KiB
    stride = n + 64
    while (stride * item) % 4096 != 192:
        stride += 1
    buf = np.empty(stride * Q + 64, dtype=dtype)
    return buf, stride, tuple(buf[i * stride:i * stride + n].reshape(shape) for i in range(Q))


def wall_links(solid, stride):
    """Ghost-cell links of halfway bounce-back: (solid cells, fluid cells) as flat buffer indices.

    For every fluid node n and direction i with s = n − c_i a wall solid node (periodic wrap):
    solid cell = population ī at s, fluid cell = population i at n (population p of node m sits
    at ``p * stride + m``, m the C-order flat node index). See :mod:`solver.lbm.kernels`.
    """
    shape = solid.shape
    fluid = solid == 0
    idx = np.arange(int(np.prod(shape)), dtype=np.int64).reshape(shape)
    gs, gf = [], []
    for i in range(1, Q):
        c = tuple(int(v) for v in C[i])
        src_solid = np.roll(solid, shift=c, axis=(0, 1, 2)) != 0   # solid[n − c_i] at n
        sel = fluid & src_solid
        n = idx[sel]
        s = np.roll(idx, shift=c, axis=(0, 1, 2))[sel]            # flat index of n − c_i
        gs.append(int(OPP[i]) * stride + s)
        gf.append(i * stride + n)
    if not gs:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    return np.concatenate(gs), np.concatenate(gf)


@njit(cache=True, parallel=True)
def _fields(F, solid, parity, Fx, Fy, Fz, weight_shift, rho_out, u_out):
    nx, ny, nz = solid.shape
    for line in prange(nx * ny):
        x = line // ny
        y = line - x * ny
        for k in range(nz):
            if solid[x, y, k]:
                rho_out[x, y, k] = 1.0
                u_out[0, x, y, k] = 0.0
                u_out[1, x, y, k] = 0.0
                u_out[2, x, y, k] = 0.0
                continue
            r = 0.0
            jx = 0.0
            jy = 0.0
            jz = 0.0
            for i in range(19):
                if parity == 0:
                    v = F[i][x, y, k]
                else:
                    # after an even step the streamed f_i(x) sits in A_ī[x − c_i] (or A_i[x]
                    # when x − c_i is a wall node: halfway bounce-back)
                    xs = (x - _CI[i, 0]) % nx
                    ys = (y - _CI[i, 1]) % ny
                    ks = (k - _CI[i, 2]) % nz
                    if solid[xs, ys, ks]:
                        v = F[i][x, y, k]
                    else:
                        v = F[_OPP[i]][xs, ys, ks]
                v += weight_shift * _W[i]
                r += v
                jx += v * _C[i, 0]
                jy += v * _C[i, 1]
                jz += v * _C[i, 2]
            rho_out[x, y, k] = r
            u_out[0, x, y, k] = (jx + 0.5 * Fx) / r
            u_out[1, x, y, k] = (jy + 0.5 * Fy) / r
            u_out[2, x, y, k] = (jz + 0.5 * Fz) / r


_C = C.astype(np.float64)
_CI = C.copy()
_W = W.copy()
_OPP = OPP.copy()


@njit(cache=True)
def _total_mass(F, solid, weight_shift):
    nx, ny, nz = solid.shape
    tot = 0.0
    for i in range(19):
        a = F[i]
        for x in range(nx):
            for y in range(ny):
                for k in range(nz):
                    if not solid[x, y, k]:
                        tot += a[x, y, k] + weight_shift * _W[i]
    return tot


@njit(cache=True)
def _wall_force(F, solid, weight_shift):
    """Momentum exchange on wall solid nodes, natural (even-parity) layout: Σ 2 f*_i c_i."""
    nx, ny, nz = solid.shape
    fx = 0.0
    fy = 0.0
    fz = 0.0
    for x in range(nx):
        for y in range(ny):
            for k in range(nz):
                if solid[x, y, k]:
                    continue
                for i in range(1, 19):
                    xx = (x + _C[i, 0]) % nx
                    yy = (y + _C[i, 1]) % ny
                    kk = (k + _C[i, 2]) % nz
                    if solid[int(xx), int(yy), int(kk)]:
                        # f*_i(x) went into the wall and came back as f_ī(x), stored in A_ī[x]
                        v = F[_OPP[i]][x, y, k] + weight_shift * _W[_OPP[i]]
                        fx += 2.0 * v * _C[i, 0]
                        fy += 2.0 * v * _C[i, 1]
                        fz += 2.0 * v * _C[i, 2]
    return fx, fy, fz


class Fluid:
    """D3Q19 fluid on an (nx, ny, nz) lattice, periodic in all axes, walls as solid nodes.

    Parameters (lattice units): ``shape``; ``tau`` (> ½); ``collision`` "bgk" or "trt"
    (Λ = ``magic``, default 3/16); ``body_force`` force density, a scalar G (along z) or a 3-vector;
    ``solid`` uint8 mask (None = no walls); ``dtype`` np.float64 or np.float32; ``rho0`` and
    ``u0`` (3-vector or (3, nx, ny, nz)) initial state (equilibrium); ``psm`` allocates the PSM
    fields; ``solid_operator`` the PSM solid operator (:data:`SOLID_OPERATORS`: "nebb", the
    default, "superposition", or "sc3", which runs the kernels of :mod:`solver.lbm.kernels_sc3`);
    ``superposition=True`` is the same as ``solid_operator="superposition"``; ``weighting`` the
    PSM weighting B(ε) that :meth:`set_psm` (ε given) and a coupling apply ("B2", the default, or
    "B1": :data:`solver.lbm.psm.WEIGHTINGS`); ``u_target`` (optional) a velocity scale checked
    against the Mach limit; ``wall_fractions`` (optional) sub-grid walls: the (fluid node,
    direction, q) wall links of :func:`solver.lbm.subgrid.wall_link_fractions` for ``solid``; links
    with q ≠ ½ then take interpolated bounce-back (:mod:`solver.lbm.subgrid`) instead of halfway
    bounce-back, with the weights of ``wall_scheme`` ("parabolic", "linear" or "quadratic");
    ``wall_covered_halfway`` (with ``psm``): a link whose fluid node or upstream node has B > 0
    keeps halfway bounce-back for that step (the coupled trials' rule, docs/design.md §4.8).
    """

    def __init__(self, shape, tau, *, collision="trt", magic=TRT_MAGIC, body_force=0.0, solid=None,
                 dtype=np.float64, rho0=1.0, u0=None, psm=False, superposition=False, u_target=None,
                 solid_operator="nebb", weighting="B2", wall_fractions=None, wall_scheme="parabolic",
                 wall_covered_halfway=False):
        shape = tuple(int(s) for s in shape)
        if len(shape) != 3 or min(shape) < 3:
            raise ParameterError("shape", f"lattice {shape} smaller than the stencil (≥ 3 nodes per axis)")
        check_tau(tau)
        if collision not in ("bgk", "trt"):
            raise ParameterError("collision", f"must be 'bgk' or 'trt', got {collision!r}")
        dtype = np.dtype(dtype)
        if dtype not in (np.dtype(np.float64), np.dtype(np.float32)):
            raise ParameterError("precision", f"float64 or float32, got {dtype}")
        bf = np.asarray(body_force, dtype=np.float64)
        bf = np.array([0.0, 0.0, float(bf)]) if bf.ndim == 0 else bf.reshape(3)
        if u_target is not None:
            check_mach(u_target, "u_target")
        self.shape = shape
        self.tau = float(tau)
        self.collision = collision
        self.omega_plus = 1.0 / self.tau
        self.omega_minus = self.omega_plus if collision == "bgk" else 1.0 / trt_tau_minus(self.tau, magic)
        self.body_force = bf
        self.dtype = dtype
        self.weight_shift = 1.0 if dtype == np.float32 else 0.0
        if solid_operator not in SOLID_OPERATORS:
            raise ParameterError("solid_operator", f"must be one of {', '.join(SOLID_OPERATORS)}, "
                                                   f"got {solid_operator!r}")
        if superposition and solid_operator not in ("nebb", "superposition"):
            raise ParameterError("superposition", f"contradicts solid_operator {solid_operator!r}")
        self.solid_operator = "superposition" if superposition else solid_operator
        self.superposition = self.solid_operator == "superposition"
        self._kernels = kernels_sc3 if self.solid_operator == "sc3" else kernels
        self._weighting_code = weighting_code(weighting)
        self.weighting = weighting
        self._buf, self._stride, self.f = _alloc_populations(shape, dtype)
        self.solid = np.zeros(shape, np.uint8) if solid is None else np.ascontiguousarray(solid, np.uint8)
        if self.solid.shape != shape:
            raise ParameterError("solid", f"mask shape {self.solid.shape} != lattice {shape}")
        self.psm = bool(psm)
        if self.psm:
            self.B = np.zeros(shape)
            self.us = np.zeros((3,) + shape)
            self.force = np.zeros((3,) + shape)
        else:  # tiny dummies (never indexed: no line has the PSM flag)
            self.B = np.zeros(shape)
            self.us = np.zeros((3, 1, 1, 1))
            self.force = np.zeros((3, 1, 1, 1))
        self.flags = np.zeros(shape[0] * shape[1], dtype=np.int64)
        self.runs = np.zeros((shape[0] * shape[1], MAX_RUNS, 3), dtype=np.int64)
        self.nruns = np.full(shape[0] * shape[1], -1, dtype=np.int64)
        self.psm_lines = np.zeros(0, dtype=np.int64)    # lines with the PSM flag (sorted or not)
        self._flags_dirty = True
        self._ghost_solid, self._ghost_fluid = wall_links(self.solid, self._stride)
        #: interpolated bounce-back at the sub-grid wall links (None: halfway bounce-back only)
        self.subgrid = None
        if wall_fractions is not None:
            if wall_scheme == "parabolic" and (collision != "bgk" or self.tau != 1.0):
                raise ParameterError("walls", "subgrid walls need collision bgk with tau 1 (their "
                                     f"weights are derived for it), got {collision} tau {self.tau:g}")
            nodes, dirs, q = wall_fractions
            self.subgrid = InterpolatedWalls(self.solid, nodes, dirs, q, self._stride, wall_scheme)
        self.wall_covered_halfway = bool(wall_covered_halfway) and self.psm
        #: False: update wall solid nodes like fluid (same fluid result; for timing the saving)
        self.skip_wall_nodes = True
        #: fluid runs of at most this many nodes between PSM runs go through the PSM update
        #: (B = 0 there: the fluid result to round-off); 0 = every fluid run stays a fluid run
        self.psm_merge_gap = PSM_MERGE_GAP
        self.parity = 0
        self.time = 0
        self._warm = [False, False]
        self.initialise(rho0, u0)

    # ----------------------------------------------------------------- state
    def initialise(self, rho0=1.0, u0=None):
        """Set every population to f^eq(ρ0, u0) (natural layout, parity 0)."""
        nx, ny, nz = self.shape
        u = np.zeros((3, nx, ny, nz)) if u0 is None else np.broadcast_to(
            np.asarray(u0, dtype=np.float64).reshape((3,) + (1,) * 3) if np.ndim(u0) == 1 else u0,
            (3, nx, ny, nz))
        rho = np.broadcast_to(np.asarray(rho0, dtype=np.float64), (nx, ny, nz))
        u2 = 1.5 * (u[0] ** 2 + u[1] ** 2 + u[2] ** 2)
        for i in range(Q):
            cu = C[i, 0] * u[0] + C[i, 1] * u[1] + C[i, 2] * u[2]
            feq = W[i] * rho * (1.0 + 3.0 * cu + 4.5 * cu * cu - u2)
            self.f[i][...] = (feq - self.weight_shift * W[i]).astype(self.dtype)
        self.parity = 0

    def set_psm(self, eps=None, B=None, us=None):
        """Set the PSM fields: ``eps`` (→ B(ε, τ), the fluid's weighting) or ``B`` directly, and ``us`` (3, nx, ny, nz).

        Marks the line flags for recomputation (nodes with B = 0 then cost nothing extra).
        """
        if not self.psm:
            raise ParameterError("psm", "Fluid was created with psm=False")
        if eps is not None:
            b_from_eps(np.ascontiguousarray(eps, dtype=np.float64), self.tau, self.B,
                       self._weighting_code)
        elif B is not None:
            self.B[...] = B
        if us is not None:
            self.us[...] = us
        self._flags_dirty = True

    def update_flags(self):
        """Recompute the per-line flags from ``solid`` and ``B`` (a full scan)."""
        _line_flags(self.solid, self.B, self.flags)
        _line_runs(self.solid, self.B, self.flags, self.runs, self.nruns, self.psm_merge_gap)
        self._flags_dirty = False
        self.psm_lines = np.flatnonzero(self.flags & PSM)

    def mark_psm_lines(self, lines) -> None:
        """The lines (index x·ny + y; repeats allowed) that hold every node with B > 0, as a
        coupling that writes B itself knows them: the PSM flag goes on exactly these lines and
        off the previously marked ones, without the full scan of :meth:`update_flags`. The
        caller guarantees B = 0 on every other line (the kernels would skip the PSM there)."""
        if self._flags_dirty:
            self.update_flags()
        cand = np.ascontiguousarray(lines, dtype=np.int64).reshape(-1)
        if len(cand) and (cand.min() < 0 or cand.max() >= len(self.flags)):
            raise ParameterError("lines", f"line indices must lie in [0, {len(self.flags)})")
        out = np.empty(len(cand), dtype=np.int64)
        n = _mark_psm_lines(self.flags, self.psm_lines, cand, out)
        self.psm_lines = out[:n]

    # ----------------------------------------------------------------- time step
    def step(self, n: int = 1):
        """Advance ``n`` LBM time steps (fused stream–collide, AA pattern, in place)."""
        if self._flags_dirty:
            self.update_flags()
        if self.psm:
            # run lists of the PSM lines from the current B and flags (the coupling may set B and
            # the PSM flag bit itself); scans only flagged lines, ≈ 8 bytes per node there
            _line_runs(self.solid, self.B, self.flags, self.runs, self.nruns, self.psm_merge_gap)
        # scalars in the population type: a float64 scalar would promote a float32 kernel
        T = self.dtype.type
        Fx, Fy, Fz = (T(v) for v in self.body_force)
        args = (*self.f, self.solid, self.flags, self.runs, self.nruns, self.B, self.us, self.force,
                T(self.omega_plus), T(self.omega_minus), Fx, Fy, Fz, T(self.weight_shift), self.superposition,
                bool(self.skip_wall_nodes))
        links = self._ghost_solid.shape[0] > 0
        for _ in range(int(n)):
            kern = self._kernels.aa_even if self.parity == 0 else self._kernels.aa_odd
            if self.parity == 1 and links:   # wall links: halfway bounce-back via ghost cells
                kernels.ghost_copy(self._buf, self._ghost_solid, self._ghost_fluid)
            if not self._warm[self.parity]:
                with vectorising_compile():
                    kern(*args)
                self._warm[self.parity] = True
            else:
                kern(*args)
            if self.parity == 1 and links:
                kernels.ghost_copy(self._buf, self._ghost_fluid, self._ghost_solid)
            if self.subgrid is not None:
                self.subgrid.apply(self._buf, self.parity ^ 1,
                                   self.B.reshape(-1) if self.wall_covered_halfway else None)
            self.parity ^= 1
            self.time += 1

    # ----------------------------------------------------------------- diagnostics
    def fields(self):
        """(ρ (nx, ny, nz), u (3, nx, ny, nz)) in lattice units; u = (Σ f c + F/2)/ρ.

        Wall solid nodes report ρ = 1, u = 0. Valid at either AA parity (after an even step
        the streamed populations are gathered from the swapped slots).
        """
        rho = np.empty(self.shape)
        u = np.empty((3,) + self.shape)
        Fx, Fy, Fz = (float(v) for v in self.body_force)
        _fields(self.f, self.solid, self.parity, Fx, Fy, Fz, self.weight_shift, rho, u)
        return rho, u

    def total_mass(self) -> float:
        """Σ f_i over fluid nodes (lattice mass units), summed in float64."""
        return _total_mass(self.f, self.solid, self.weight_shift)

    def wall_force(self):
        """Hydrodynamic force on the wall solid nodes (momentum exchange, lattice units).

        Needs the natural layout (parity 0, i.e. after an even number of steps).
        """
        if self.parity != 0:
            raise RuntimeError("wall_force needs parity 0 (call after an even number of steps)")
        return np.array(_wall_force(self.f, self.solid, self.weight_shift))

    def psm_force(self, mask=None):
        """Σ of the per-node PSM force density (over ``mask`` if given), lattice units."""
        if mask is None:
            sel = self.B > 0
        else:
            sel = mask & (self.B > 0)
        return np.array([self.force[a][sel].sum() for a in range(3)])

    @property
    def nu(self) -> float:
        return viscosity_from_tau(self.tau)
