"""The solid sphere's volume and mass: the one definition every module uses (the DEM state, the
pressure-gradient force, φ̄ of the injection region, sub-stepping and the verification cases).

Any unit: R in m gives m³ and kg; R in δx gives δx³. Both accept scalars or arrays. Each keeps the
order of operations the solver has always used (floating-point products do not associate, and a
last-bit change in a particle's mass moves a whole trial).
"""
from __future__ import annotations

import math

import numpy as np


def sphere_volume(radius, count=1):
    """V = count · (4/3)π R³: the volume of ``count`` spheres of radius R (count 1: one sphere)."""
    return count * (4.0 / 3.0) * math.pi * np.asarray(radius, dtype=np.float64) ** 3


def sphere_mass(density, radius):
    """m = ρ (4/3)π R³, evaluated as ρ·4/3·π·R³ (kg for ρ in kg/m³, R in m)."""
    return density * 4.0 / 3.0 * np.pi * np.asarray(radius, dtype=np.float64) ** 3
