"""The fluid on a CUDA device: :class:`CudaFluid`, the interface of :class:`solver.lbm.fluid.Fluid`
with the populations and the PSM fields in device memory and the step run by the kernels of
:mod:`solver.lbm.cuda_kernels` (docs/gpu.md).

Construction, checks and the initial state are the CPU Fluid's (a host Fluid is built, its
populations copied to the device); the host copy is kept as the staging buffer of the diagnostics
(:meth:`fields`, :meth:`total_mass`, :meth:`wall_force`, which copy the populations back and run
the CPU's code on them). ``B``, ``us``, ``force`` are device arrays (flat S, 3·S, 3·S; float64);
:meth:`set_psm` and :meth:`psm_fields` move them from and to the host. There are no line flags:
every thread tests its node (wall solid: no work; B > 0: the PSM update).

Device memory: 19 S populations (4 or 8 bytes) + 7 S float64 PSM fields + S bytes of wall mask
= 133 (f32) or 209 (f64) bytes per node, plus the coupling's 4 S float64 workspace
(:mod:`solver.coupling.cuda_system`): see :func:`device_bytes`.
"""
from __future__ import annotations

import numpy as np
from numba import cuda

from solver.errors import ParameterError
from solver.lbm import fluid as _fluid
from solver.lbm import cuda_kernels as _k
from solver.lbm.lattice import Q

#: threads per block of the node kernels
BLOCK = 128


def device_bytes(shape, dtype, psm: bool = True, coupling: bool = True) -> int:
    """Device memory of one fluid (and its coupling workspace), bytes."""
    S = int(np.prod(shape))
    b = Q * S * np.dtype(dtype).itemsize + S
    b += 7 * S * 8 if psm else 0
    b += 4 * S * 8 if coupling else 0
    return b


def _blocks(n: int) -> int:
    return max(1, (int(n) + BLOCK - 1) // BLOCK)


class CudaFluid:
    """D3Q19 fluid on a CUDA device; the parameters and meaning of :class:`Fluid`."""

    backend = "cuda"

    def __init__(self, shape, tau, **kw):
        host = _fluid.Fluid(shape, tau, **kw)
        self.host = host
        self.shape = host.shape
        self.tau = host.tau
        self.collision = host.collision
        self.omega_plus = host.omega_plus
        self.omega_minus = host.omega_minus
        self.body_force = host.body_force
        self.dtype = host.dtype
        self.weight_shift = host.weight_shift
        self.superposition = host.superposition
        if host.weighting != "B2" or host.solid_operator == "sc3" or host.subgrid is not None:
            raise ParameterError("backend", "cuda runs B2 weighting, the nebb or superposition "
                                            "operator and halfway bounce-back walls only")
        self.weighting = host.weighting           # the mapping's B(ε) (device: b_weight, B2)
        self.solid_operator = host.solid_operator
        self.psm = host.psm
        self.solid = host.solid                       # host copy (the mapping reads it)
        self.S = S = int(np.prod(self.shape))
        self.A = cuda.to_device(np.stack(host.f).reshape(-1))
        self.d_solid = cuda.to_device(self.solid.reshape(-1))
        self.B = cuda.to_device(np.zeros(S))
        self.us = cuda.to_device(np.zeros(3 * S))
        self.force = cuda.to_device(np.zeros(3 * S))
        gs, gf = _fluid.wall_links(self.solid, S)
        self._ghost_solid = cuda.to_device(gs)
        self._ghost_fluid = cuda.to_device(gf)
        self._n_links = int(len(gs))
        self.parity = 0
        self.time = 0

    # ----------------------------------------------------------------- state
    @property
    def f(self):
        """The 19 populations, (nx, ny, nz) each, copied to the host (storage as on the CPU)."""
        a = self.A.copy_to_host().reshape((Q,) + self.shape)
        return tuple(a[i] for i in range(Q))

    def set_populations(self, f) -> None:
        """Replace the populations with ``f`` (19, nx, ny, nz) in this fluid's storage."""
        a = np.ascontiguousarray(np.asarray(f, dtype=self.dtype).reshape(Q, *self.shape))
        self.A.copy_to_device(a.reshape(-1))

    def initialise(self, rho0=1.0, u0=None):
        """Set every population to f^eq(ρ0, u0) (parity 0), as :meth:`Fluid.initialise`."""
        self.host.initialise(rho0, u0)
        self.set_populations(np.stack(self.host.f))
        self.parity = 0

    def set_psm(self, eps=None, B=None, us=None):
        """Set B (from ``eps`` or given) and u_s (3, nx, ny, nz) on the device (host arrays in)."""
        h = self.host
        h.set_psm(eps=eps, B=B, us=us)
        self.B.copy_to_device(np.ascontiguousarray(h.B).reshape(-1))
        self.us.copy_to_device(np.ascontiguousarray(h.us).reshape(-1))

    def psm_fields(self):
        """(B (nx, ny, nz), u_s (3, nx, ny, nz), force (3, nx, ny, nz)) copied to the host."""
        sh = self.shape
        return (self.B.copy_to_host().reshape(sh), self.us.copy_to_host().reshape((3,) + sh),
                self.force.copy_to_host().reshape((3,) + sh))

    def update_flags(self):
        """Nothing to do: the device kernels test each node (the CPU's line flags are not used)."""

    def mark_psm_lines(self, lines) -> None:
        """Nothing to do (see :meth:`update_flags`)."""

    # ----------------------------------------------------------------- time step
    def step(self, n: int = 1):
        """Advance ``n`` LBM steps (AA pattern, in place, on the device)."""
        T = self.dtype.type
        Fx, Fy, Fz = (T(v) for v in self.body_force)
        args = (self.A, np.int64(self.shape[0]), np.int64(self.shape[1]), np.int64(self.shape[2]),
                self.d_solid, self.B, self.us, self.force, T(self.omega_plus), T(self.omega_minus),
                Fx, Fy, Fz, T(self.weight_shift), bool(self.superposition))
        nb = _blocks(self.S)
        lb = _blocks(self._n_links)
        for _ in range(int(n)):
            if self.parity == 0:
                _k.aa_even[nb, BLOCK](*args)
            else:
                if self._n_links:
                    _k.ghost_copy[lb, BLOCK](self.A, self._ghost_solid, self._ghost_fluid)
                _k.aa_odd[nb, BLOCK](*args)
                if self._n_links:
                    _k.ghost_copy[lb, BLOCK](self.A, self._ghost_fluid, self._ghost_solid)
            self.parity ^= 1
            self.time += 1

    def synchronize(self) -> None:
        cuda.synchronize()

    # ----------------------------------------------------------------- diagnostics
    def _host_populations(self):
        return self.f

    def fields(self):
        """(ρ, u) in lattice units, as :meth:`Fluid.fields` (computed on the host)."""
        rho = np.empty(self.shape)
        u = np.empty((3,) + self.shape)
        Fx, Fy, Fz = (float(v) for v in self.body_force)
        _fluid._fields(self._host_populations(), self.solid, self.parity, Fx, Fy, Fz,
                       self.weight_shift, rho, u)
        return rho, u

    def total_mass(self) -> float:
        return _fluid._total_mass(self._host_populations(), self.solid, self.weight_shift)

    def wall_force(self):
        if self.parity != 0:
            raise RuntimeError("wall_force needs parity 0 (call after an even number of steps)")
        return np.array(_fluid._wall_force(self._host_populations(), self.solid, self.weight_shift))

    def psm_force(self, mask=None):
        B, _, force = self.psm_fields()
        sel = B > 0 if mask is None else (mask & (B > 0))
        return np.array([force[a][sel].sum() for a in range(3)])

    @property
    def nu(self) -> float:
        return self.host.nu
