"""Particle state of the DEM: float64 structure-of-arrays in SI units (m, s, kg).

Tangential-history springs live per particle in a fixed number of slots: ``hist_partner[i, k]``
is the partner of slot k (a particle index j > i, or ``-(w + 1)`` for wall object w: 0 = lower
plane x = 0, 1 = upper plane x = x_hi, 2 + b = ridge box b; :data:`EMPTY` when unused) and
``hist_xi[i, k]`` its spring ξ (m). A pair contact is stored in the row of the lower index.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from solver.errors import ParameterError
from .sphere import sphere_mass

EMPTY = np.iinfo(np.int64).min
MAX_CONTACTS = 24
# history partner codes of the wall objects: the planes, and ridge box b at FIRST_BOX − b
LOWER_PLANE = -1
UPPER_PLANE = -2
FIRST_BOX = -3


@dataclass
class ParticleState:
    """position, velocity (m, m/s; (n, 3)), omega (rad/s; (n, 3)), radius (m), mass (kg),
    inertia (kg m²), alive (uint8: 1 in the domain, 0 removed), fixed (uint8: 1 = not integrated,
    keeps its velocity), exit_time (s; NaN until removed past the outlet), history slots, and the
    interaction force/torque of the last evaluation (N, N m)."""

    position: np.ndarray
    velocity: np.ndarray
    omega: np.ndarray
    radius: np.ndarray
    mass: np.ndarray
    inertia: np.ndarray
    alive: np.ndarray
    fixed: np.ndarray
    exit_time: np.ndarray
    hist_partner: np.ndarray
    hist_xi: np.ndarray
    force: np.ndarray
    torque: np.ndarray
    forces_valid: bool = False

    @property
    def n(self) -> int:
        return self.radius.size

    def copy(self) -> "ParticleState":
        return ParticleState(**{k: (v.copy() if isinstance(v, np.ndarray) else v)
                                for k, v in self.__dict__.items()})


def make_state(position, radius, density, velocity=None, omega=None, fixed=None) -> ParticleState:
    """Build a :class:`ParticleState` of solid spheres (mass ρπd³/6, inertia 2/5 m R²).

    position (n, 3) m; radius scalar or (n,) m (> 0); density kg/m³ (> 0).
    """
    pos = np.array(position, dtype=np.float64).reshape(-1, 3)
    n = pos.shape[0]
    rad = np.broadcast_to(np.asarray(radius, dtype=np.float64), (n,)).copy()
    if not np.all(np.isfinite(rad) & (rad > 0)):
        raise ParameterError("diameter", "particle diameters must be > 0 m")
    if not (np.isfinite(density) and density > 0):
        raise ParameterError("density", f"must be > 0 kg/m^3, got {density!r}")
    mass = sphere_mass(density, rad)
    vel = np.zeros((n, 3)) if velocity is None else np.array(velocity, dtype=np.float64).reshape(n, 3)
    om = np.zeros((n, 3)) if omega is None else np.array(omega, dtype=np.float64).reshape(n, 3)
    fx = np.zeros(n, np.uint8) if fixed is None else np.asarray(fixed, dtype=np.uint8).copy()
    return ParticleState(
        position=pos, velocity=vel, omega=om, radius=rad, mass=mass, inertia=0.4 * mass * rad ** 2,
        alive=np.ones(n, np.uint8), fixed=fx, exit_time=np.full(n, np.nan),
        hist_partner=np.full((n, MAX_CONTACTS), EMPTY, np.int64),
        hist_xi=np.zeros((n, MAX_CONTACTS, 3)), force=np.zeros((n, 3)), torque=np.zeros((n, 3)),
    )


def append_particles(state: ParticleState, other: ParticleState) -> ParticleState:
    """A new state with ``other``'s particles appended (used by injection)."""
    kw = {}
    for k, v in state.__dict__.items():
        if isinstance(v, np.ndarray):
            kw[k] = np.concatenate([v, getattr(other, k)], axis=0)
    return ParticleState(**kw, forces_valid=False)
