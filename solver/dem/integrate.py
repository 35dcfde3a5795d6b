"""Velocity-Verlet integration of (2.8) with n_sub DEM sub-steps per LBM step (SI units).

Per sub-step (dt = dt_lbm / n_sub): half kick v += dt/2 (F_int + F_ext)/m, ω += dt/2 T/I;
drift x += dt v (y wrapped into [0, h)); particles with z ≥ l are removed (alive = 0) with their
exit time recorded; interaction forces re-evaluated; second half kick. ``F_ext`` (the
hydrodynamic force) is held constant over the n_sub sub-steps. Torque comes from the tangential
contact force only (no rolling friction, no hydrodynamic torque unless passed in ``t_ext``).
Fixed particles keep their velocity (prescribed motion) and are not kicked.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit

from solver.dlvo import DLVOConstants
from solver.errors import ParameterError
from .forces import compute_forces
from .kernel_args import Cell, ContactLaw, DLVOLaw, particles_of
from .materials import Material
from .state import EMPTY, ParticleState
from .walls import check_boxes


@dataclass
class Geometry:
    """Test-cell geometry for the DEM (m): upper recessed plane at x = x_hi (lower at x = 0),
    spanwise period h, outlet at z = l, ridge boxes (n, 2, 3) [lo, hi] corners."""

    x_hi: float
    h: float
    l: float
    boxes: np.ndarray = field(default_factory=lambda: np.zeros((0, 2, 3)))

    def __post_init__(self):
        for k in ("x_hi", "h", "l"):
            v = getattr(self, k)
            if not (np.isfinite(v) and v > 0):
                raise ParameterError(k, f"must be > 0 m, got {v!r}")
        self.boxes = check_boxes(self.boxes)

    def cell(self) -> Cell:
        """The kernels' view of the cell: cell lists over z = 0..l, the outlet at l."""
        return Cell(self.boxes, float(self.x_hi), float(self.h), 0.0, float(self.l))


@dataclass
class DEMParams:
    """Material, Hamaker constants (J; A132 particle–wall, A131 particle–particle; 0 = no DLVO
    kernel for that kind) and DLVO constants."""

    material: Material = field(default_factory=Material)
    hamaker_wall: float = 0.0
    hamaker_pair: float = 0.0
    dlvo: DLVOConstants = field(default_factory=DLVOConstants)

    def __post_init__(self):
        for k in ("hamaker_wall", "hamaker_pair"):
            v = getattr(self, k)
            if not (np.isfinite(v) and v >= 0):
                raise ParameterError(k, f"Hamaker constant must be >= 0 J, got {v!r}")

    def contact_law(self) -> ContactLaw:
        """The Hertz/Coulomb parameters of the kernels (Y*, G*, β, μ)."""
        m = self.material
        return ContactLaw(float(m.y_eff), float(m.g_eff), float(m.beta), float(m.friction))

    def dlvo_law(self) -> DLVOLaw:
        """The Hamaker constants and DLVO constants of the kernels."""
        return DLVOLaw(*(float(v) for v in (self.hamaker_wall, self.hamaker_pair, *self.dlvo.as_tuple())))


@njit(cache=True)
def _advance(b, f_ext, t_ext, cell, t0, dt, n_sub, law, el):
    """n_sub velocity-Verlet sub-steps of dt from time t0; particles past z = cell.z_hi leave."""
    pos = b.position
    vel = b.velocity
    omega = b.omega
    mass = b.mass
    inertia = b.inertia
    alive = b.alive
    fixed = b.fixed
    force = b.force
    torque = b.torque
    h = cell.h
    l = cell.z_hi
    n = pos.shape[0]
    t = t0
    ncontact = 0
    for s in range(n_sub):
        t = t0 + (s + 1) * dt
        for i in range(n):
            if not alive[i]:
                continue
            if not fixed[i]:
                im = 0.5 * dt / mass[i]
                ii = 0.5 * dt / inertia[i]
                for k in range(3):
                    vel[i, k] += im * (force[i, k] + f_ext[i, k])
                    omega[i, k] += ii * (torque[i, k] + t_ext[i, k])
            for k in range(3):
                pos[i, k] += dt * vel[i, k]
            pos[i, 1] -= h * np.floor(pos[i, 1] / h)
            if pos[i, 2] >= l:
                alive[i] = 0
                b.exit_time[i] = t
                for k in range(3):
                    force[i, k] = 0.0
                    torque[i, k] = 0.0
                for k in range(b.hist_partner.shape[1]):
                    b.hist_partner[i, k] = EMPTY
        ncontact = compute_forces(b, cell, law, el, dt)
        for i in range(n):
            if not alive[i] or fixed[i]:
                continue
            im = 0.5 * dt / mass[i]
            ii = 0.5 * dt / inertia[i]
            for k in range(3):
                vel[i, k] += im * (force[i, k] + f_ext[i, k])
                omega[i, k] += ii * (torque[i, k] + t_ext[i, k])
    return ncontact


class DEM:
    """A DEM system: particle state + parameters + geometry, advanced one LBM step at a time.

    ``step(f_ext, dt_lbm, n_sub)`` advances by dt_lbm with n_sub velocity-Verlet sub-steps of
    dt_lbm / n_sub, holding the external force ``f_ext`` (N, (n, 3)) constant. ``t`` is the time
    (s). Removed particles keep their last state with ``alive = 0`` and ``exit_time`` set.
    """

    def __init__(self, state: ParticleState, params: DEMParams, geometry: Geometry, t: float = 0.0):
        self.state = state
        self.params = params
        self.geometry = geometry
        self.t = float(t)
        self.n_contacts = 0

    def _ensure_forces(self):
        s, g = self.state, self.geometry
        if not s.forces_valid:
            self.n_contacts = compute_forces(particles_of(s), g.cell(), self.params.contact_law(),
                                             self.params.dlvo_law(), 0.0)
            s.forces_valid = True

    def step(self, f_ext=None, dt_lbm: float = 1e-8, n_sub: int = 1, t_ext=None) -> np.ndarray:
        """Advance by ``dt_lbm`` (s) in ``n_sub`` ≥ 1 sub-steps; returns the indices of particles
        removed past the outlet during this step."""
        if int(n_sub) < 1:
            raise ParameterError("n_sub", f"must be >= 1, got {n_sub!r}")
        if not (dt_lbm > 0):
            raise ParameterError("dt", f"must be > 0 s, got {dt_lbm!r}")
        s, g = self.state, self.geometry
        n = s.n
        fe = np.zeros((n, 3)) if f_ext is None else np.ascontiguousarray(f_ext, dtype=np.float64)
        te = np.zeros((n, 3)) if t_ext is None else np.ascontiguousarray(t_ext, dtype=np.float64)
        self._ensure_forces()
        was = s.alive.copy()
        self.n_contacts = _advance(particles_of(s), fe, te, g.cell(), self.t, dt_lbm / int(n_sub),
                                   int(n_sub), self.params.contact_law(), self.params.dlvo_law())
        self.t += dt_lbm
        return np.nonzero(was.astype(bool) & ~s.alive.astype(bool))[0]

    def kinetic_energy(self) -> float:
        """Translational + rotational kinetic energy of the live, free particles (J)."""
        s = self.state
        m = (s.alive > 0) & (s.fixed == 0)
        return float(0.5 * np.sum(s.mass[m] * np.sum(s.velocity[m] ** 2, 1))
                     + 0.5 * np.sum(s.inertia[m] * np.sum(s.omega[m] ** 2, 1)))
