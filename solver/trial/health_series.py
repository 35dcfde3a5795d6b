"""A trial's health series (docs/dataset.md ``hs_*``, docs/design.md §5): its columns, the
moving particles' interior excess one of them records, and the thinning of long series. Split
from :mod:`solver.trial.run`, which takes a row at each progress sample and at a failure."""
from __future__ import annotations

import math

import numpy as np

#: A trial's health series (docs/dataset.md): at each progress sample and at a failure, the full
#: check's max |ρ − 1| over non-wall nodes (lattice units), fluid lattice Mach number, largest
#: particle–particle or particle–wall overlap (in d) and relative mass drift, the largest
#: particle speed (m/s) since the previous row, and the largest |ρ − 1| over the nodes no particle
#: covers fully (B < 1 in the last step's map): the free fluid and the particles' surface layers,
#: without their interiors (where NEBB moves mass in, docs/design.md §8 item 13), and over the
#: moving particles (speed ≥ v_stop_frac ⟨v⟩ nominal) the largest |ρ_int − 1| of the mean density
#: over the nodes one covers fully (the excess a moving particle drags the fluid with, §8 item 13;
#: NaN when no moving particle covers a node fully)
HEALTH_COLUMNS = ("t", "rho_dev_max", "mach_max", "overlap_max_d", "mass_drift", "particle_v_max",
                  "rho_dev_free_max", "rho_int_moving_max")
HEALTH_TAIL = 10


def interior_moving_max(idx, rho_int, state, v_min: float) -> float:
    """HEALTH_COLUMNS' ``rho_int_moving_max``: over the particles ``idx`` (state indices of the
    last map's particles, −1 dropped; :meth:`solver.coupling.system.CoupledSystem.interior_density`)
    whose mean interior density ``rho_int`` is finite and that are present in ``state`` and move
    at ≥ ``v_min`` (m/s), the largest |ρ_int − 1|; NaN when there is none."""
    idx, rin = np.asarray(idx), np.asarray(rho_int, dtype=np.float64)
    ok = (idx >= 0) & np.isfinite(rin)
    idx, rin = idx[ok], rin[ok]
    moving = state.alive[idx].astype(bool) & (np.sqrt((state.velocity[idx] ** 2).sum(1)) >= v_min)
    return float(np.abs(rin[moving] - 1.0).max()) if moving.any() else math.nan


def thin_list(v: list, n: int) -> list:
    """At most about ``n`` of the items of ``v``, evenly spaced, first and last kept."""
    if len(v) <= n:
        return list(v)
    idx = np.unique(np.round(np.linspace(0, len(v) - 1, n)).astype(int))
    return [v[i] for i in idx]


def health_series(rows: list, n_max: int) -> dict:
    """The health rows as lists per HEALTH_COLUMNS: thinned to ``n_max`` over the trial, the last
    HEALTH_TAIL rows (the approach to a failure) kept whole."""
    if len(rows) > n_max:
        rows = thin_list(rows[:-HEALTH_TAIL], n_max - HEALTH_TAIL) + rows[-HEALTH_TAIL:]
    return {k: [r[i] for r in rows] for i, k in enumerate(HEALTH_COLUMNS)}
