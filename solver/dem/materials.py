"""Contact material of the DEM (§2.2; LIGGGHTS ``hertz`` + ``tangential history``), SI units.

Effective quantities for two bodies of the same material (walls and ridges are given the particle
material, as a LIGGGHTS wall with the same atom type):

* Y* = 1 / Σ (1 − ν²)/Y = Y / (2 (1 − ν²))            [Pa]
* G* = 1 / Σ 2 (2 − ν)(1 + ν)/Y = Y / (4 (2 − ν)(1 + ν)) [Pa]
  (equivalently 1/G* = Σ (2 − ν_i)/G_i with G = Y / (2(1 + ν)); at ν = 0.5, G* = Y/9)
* β = ln e / √(ln² e + π²)
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from solver.errors import ParameterError


@dataclass(frozen=True)
class Material:
    """Young's modulus ``youngs_modulus`` [Pa], Poisson ratio ``poisson`` ∈ (−1, 0.5], restitution
    ``restitution`` ∈ (0, 1], Coulomb friction ``friction`` ≥ 0, density ``density`` [kg/m³].
    Defaults: the paper (Y = 5 MPa, ν = 0.5, e = 0.8, μ = 1.0, ρ_p = 3.5 × 1000 kg/m³)."""

    youngs_modulus: float = 5.0e6
    poisson: float = 0.5
    restitution: float = 0.8
    friction: float = 1.0
    density: float = 3500.0

    def __post_init__(self):
        if not (math.isfinite(self.youngs_modulus) and self.youngs_modulus > 0):
            raise ParameterError("youngs_modulus", f"must be > 0 Pa, got {self.youngs_modulus!r}")
        if not (-1.0 < self.poisson <= 0.5):
            raise ParameterError("poisson", f"must be in (-1, 0.5], got {self.poisson!r}")
        if not (0.0 < self.restitution <= 1.0):
            raise ParameterError("restitution", f"must be in (0, 1], got {self.restitution!r}")
        if not (math.isfinite(self.friction) and self.friction >= 0):
            raise ParameterError("mu", f"friction must be >= 0, got {self.friction!r}")
        if not (math.isfinite(self.density) and self.density > 0):
            raise ParameterError("density", f"must be > 0 kg/m^3, got {self.density!r}")

    @property
    def y_eff(self) -> float:
        """Y* [Pa] for two bodies of this material."""
        return 1.0 / (2.0 * (1.0 - self.poisson ** 2) / self.youngs_modulus)

    @property
    def g_eff(self) -> float:
        """G* [Pa] for two bodies of this material (LIGGGHTS definition)."""
        return 1.0 / (2.0 * 2.0 * (2.0 - self.poisson) * (1.0 + self.poisson) / self.youngs_modulus)

    @property
    def beta(self) -> float:
        """β = ln e / √(ln² e + π²) (≤ 0; 0 for e = 1)."""
        le = math.log(self.restitution)
        return le / math.sqrt(le * le + math.pi ** 2)


def hertz_contact_time(m_eff: float, r_eff: float, y_eff: float, v_impact: float) -> float:
    """Hertz contact duration of an elastic impact, s: 2.868 (m*² / (R* Y*² v))^{1/5}."""
    return 2.868 * (m_eff ** 2 / (r_eff * y_eff ** 2 * v_impact)) ** 0.2
