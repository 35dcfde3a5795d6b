"""SI ↔ lattice-unit conversions for the coupling (docs/design.md §3).

Lattice units: δx = d/N, δt = ν* δx²/ν, ρ_f = 1. The DEM frame is the lattice frame × δx
(lower recessed wall plane at x = 0 in both).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError


@dataclass(frozen=True)
class LatticeUnits:
    """Unit system of one scene: ``dx_si`` (m), ``dt_si`` (s), ``rho_si`` (fluid density, kg m⁻³)."""

    dx_si: float
    dt_si: float
    rho_si: float

    def __post_init__(self):
        for name in ("dx_si", "dt_si", "rho_si"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise ParameterError(name, f"must be a positive finite number, got {v!r}")

    # lengths / positions -------------------------------------------------------------------
    def length_to_lu(self, x_si):
        """m → δx (positions: same frame, lower recessed plane at 0)."""
        return np.asarray(x_si, dtype=np.float64) / self.dx_si

    def length_to_si(self, x_lu):
        return np.asarray(x_lu, dtype=np.float64) * self.dx_si

    # velocities ------------------------------------------------------------------------------
    def velocity_to_lu(self, v_si):
        """m s⁻¹ → δx/δt."""
        return np.asarray(v_si, dtype=np.float64) * (self.dt_si / self.dx_si)

    def velocity_to_si(self, v_lu):
        return np.asarray(v_lu, dtype=np.float64) * (self.dx_si / self.dt_si)

    def angular_velocity_to_lu(self, w_si):
        """rad s⁻¹ → rad/δt."""
        return np.asarray(w_si, dtype=np.float64) * self.dt_si

    # forces / torques ------------------------------------------------------------------------
    @property
    def force_scale(self) -> float:
        """N per lattice force unit: ρ δx⁴/δt² (mass ρ δx³ × length δx / time²)."""
        return self.rho_si * self.dx_si ** 4 / self.dt_si ** 2

    @property
    def torque_scale(self) -> float:
        """N m per lattice torque unit: ρ δx⁵/δt²."""
        return self.force_scale * self.dx_si

    def force_to_si(self, f_lu):
        return np.asarray(f_lu, dtype=np.float64) * self.force_scale

    def torque_to_si(self, t_lu):
        return np.asarray(t_lu, dtype=np.float64) * self.torque_scale
