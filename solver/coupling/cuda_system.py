"""The coupled system on the CUDA backend: :class:`CudaCoupledSystem` is
:class:`~solver.coupling.system.CoupledSystem` with a :class:`~solver.lbm.cuda_fluid.CudaFluid`
and the mapping, scatter, gather and clear run as the device kernels of
:mod:`solver.coupling.cuda_map`. The DEM stays on the host.

What crosses per coupled step (measured as :attr:`bytes_to_device` / :attr:`bytes_to_host`):
the present particles' centre, mapped radius, velocity and angular velocity to the device (10
float64 = 80 B per particle) and their hydrodynamic force and torque back (6 float64 = 48 B per
particle): 128 B per particle per step, ≈ 38 kB at 300 particles, and nothing per node. The
populations stay on the device; diagnostics that need the flow (health checks every
``health_every`` steps, injection's local fluid velocity, snapshots) copy it back when they run.
"""
from __future__ import annotations

import numpy as np
from numba import cuda

from solver.coupling import cuda_map as _cm
from solver.coupling.mapping import METHODS
from solver.coupling.system import CoupledSystem
from solver.errors import ParameterError
from solver.lbm.psm import b_from_eps


class CudaCoupledSystem(CoupledSystem):
    """Fluid on the device + host DEM; the arguments of :class:`CoupledSystem`."""

    def __init__(self, fluid, dem, units, **kw):
        if getattr(fluid, "backend", "cpu") != "cuda":
            raise ParameterError("fluid", "CudaCoupledSystem needs a CudaFluid")
        if kw.get("method", "linear") in ("tclb", "tclb_split"):
            raise ParameterError("mapping", f"{kw['method']!r} (the paper's code's sharing rule, "
                                            "an ablation) runs on the cpu backend only")
        super().__init__(fluid, dem, units, **kw)
        S = fluid.S
        self._eps_sum = cuda.to_device(np.zeros(S))
        self._usacc = cuda.to_device(np.zeros(3 * S))
        self._P = None                 # device particle array of the last map
        self._on_fluid = False         # its B, u_s still on the fluid
        self.bytes_to_device = 0       # of the last step
        self.bytes_to_host = 0

    def _args(self):
        g = self.grid
        return (np.int64(g.nx), np.int64(g.ny), np.int64(g.nz), np.float64(g.o_x),
                bool(g.periodic_z))

    def _clear_map(self):
        if self._P is not None and self._on_fluid:
            f = self.fluid
            _cm.clear[self._P.shape[0], _cm.BLOCK](self._P, *self._args(), self._eps_sum,
                                                   self._usacc, f.B, f.us)
        self._on_fluid = False

    def _map_and_scatter(self, s, live) -> None:
        u = self.units
        self._P = None
        self.bytes_to_device = 0
        self.bytes_to_host = 0
        if not len(live):
            return
        P = np.empty((len(live), 10))
        P[:, 0:3] = s.position[live] / u.dx_si
        P[:, 3] = self._lattice_radius(s.radius[live])
        P[:, 4:7] = s.velocity[live] * (u.dt_si / u.dx_si)
        P[:, 7:10] = s.omega[live] * u.dt_si
        if not (np.all(np.isfinite(P)) and np.all(P[:, 3] > 0.5)):
            raise ParameterError("coupling.mapping", "positions must be finite and radii > 0.5 δx")
        dP = cuda.to_device(P)
        self.bytes_to_device = P.nbytes
        f = self.fluid
        n, a = len(live), self._args()
        code = np.int64(METHODS[self.method])
        _cm.map_eps[n, _cm.BLOCK](dP, *a, code, np.int64(self.exact_n_sub), f.d_solid,
                                  self._eps_sum, self._usacc)
        _cm.map_finish[n, _cm.BLOCK](dP, *a, np.float64(f.tau), self._eps_sum, self._usacc, f.B, f.us)
        self._P = dP
        self._on_fluid = True

    def _gather(self, live):
        f = self.fluid
        n = len(live)
        out = cuda.device_array((n, 6))
        _cm.gather[n, _cm.BLOCK](self._P, *self._args(), np.int64(METHODS[self.method]),
                                 np.int64(self.exact_n_sub), f.d_solid, self._eps_sum, f.force, out)
        FT = out.copy_to_host()
        self.bytes_to_host = FT.nbytes
        return FT[:, 0:3].copy(), FT[:, 3:6].copy()

    def solid_fraction(self) -> np.ndarray:
        """Dense ε = min(Σε, 1) of the last step's map (copied from the device)."""
        if self._P is None:
            return np.zeros(self.grid.shape)
        return np.minimum(self._eps_sum.copy_to_host(), 1.0).reshape(self.grid.shape)

    def psm_weight(self) -> np.ndarray:
        out = np.zeros(self.grid.shape)
        b_from_eps(self.solid_fraction(), self.fluid.tau, out)
        return out

    def _load_fluid(self, d: dict) -> None:
        f = self.fluid
        f.set_populations(d["fluid_f"])
        f.B.copy_to_device(np.zeros(f.S))
        f.us.copy_to_device(np.zeros(3 * f.S))
        self._eps_sum.copy_to_device(np.zeros(f.S))
        self._usacc.copy_to_device(np.zeros(3 * f.S))
        self._P = None
