"""Shared by the DEM verification cases: the record builder and the paper's scene (water,
d = 5 µm, d/δx = 10, ν* = 1/6), its LBM time step and Stokes-drag coefficient (SI units)."""
from __future__ import annotations

import math

import numpy as np

from solver import dlvo
from solver.trial.derive import lattice_time_step
from ..registry import Record as _Record


def _clean(x):
    """Plain-Python copy of numbers/containers (numpy scalars → float/int/bool) for JSON."""
    if isinstance(x, dict):
        return {str(k): _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    if isinstance(x, np.ndarray):
        return _clean(x.tolist())
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        return float(x)
    return x


def Record(name, group, value, reference, tolerance, units, passed, details=None,
           report_only=False, note=""):
    """A :class:`solver.verification.registry.Record` with plain-Python fields (JSON-ready)."""
    return _Record(name, group, float(value), float(reference), float(tolerance), units,
                   bool(passed), _clean(details or {}), bool(report_only), str(note))

# The paper's scene (docs/design.md §3): water, d = 5 µm, d/δx = 10, ν* = 1/6.
D = 5e-6
RHO_F = 1000.0
NU = 1.0e-6
RHO_RATIO = 3.5
SIGMA = dlvo.SIGMA


def lbm_dt(d=D, resolution=10, nu=NU, tau=1.0):
    """LBM time step δt = ν* δx²/ν (s) of the scene (:func:`solver.trial.derive.lattice_time_step`)."""
    return lattice_time_step(d, resolution, nu, tau)


def stokes_coeff(d=D, rho_f=RHO_F, nu=NU):
    """Stokes drag coefficient 3πρ_f ν d (kg/s)."""
    return 3.0 * math.pi * rho_f * nu * d
