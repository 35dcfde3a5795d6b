"""Choice of n_sub, the number of DEM sub-steps per LBM step (docs/design.md §4.6).

n_sub = max of three bounds and a floor, and ``reason`` names the one that set it:

* ``paper``: the rule at the end of §2.3 — 8 for Ad_w ≤ 9, 1 for Ad_w ≥ 70, linear in between
  (rounded up). It is a floor only where the wall is electrostatic (Ad_w > 0); without any DLVO
  (Ad_w = Ad_p = 0) no sub-stepping is needed for it.
* ``contact``: ≥ ``steps_per_contact`` (20) DEM steps per Hertz contact duration
  t_c = 2.868 (m*²/(R* Y*² v))^{1/5} at the scene velocity v (pair and wall, the shorter).
* ``dlvo_wall`` / ``dlvo_pair``: ω δt_dem ≤ ``omega_dt_max`` with ω = √(k_max/m*), k_max the
  largest |dF_e/dζ| of the (ramped) DLVO force between ζ = 0 and 5σ (the primary minimum; the
  stiffest point is just outside the ramp start 0.6σ). Velocity Verlet is unstable for ω δt > 2;
  the default 1.0 keeps a factor 2.
* ``floor``: the scene's ``n_sub_min`` (1: none), an ablation; 8 is the §2.3 rule read for a
  mechanical scene (Ad_w = 0 ≤ 9), which the ``paper`` bound does not apply (docs/design.md §4.6).
"""
from __future__ import annotations

import math

import numpy as np

from solver import dlvo as _dlvo
from solver.errors import ParameterError
from .materials import Material, hertz_contact_time
from .sphere import sphere_mass


def paper_n_sub(ad_w: float) -> int:
    """§2.3 rule: 8 for Ad_w ≤ 9, 1 for Ad_w ≥ 70, linear between (rounded up)."""
    if ad_w <= 9.0:
        return 8
    if ad_w >= 70.0:
        return 1
    return int(math.ceil(8.0 - 7.0 * (ad_w - 9.0) / 61.0 - 1e-12))


def dlvo_stiffness(kind: str, hamaker: float, diameter: float, constants=None) -> float:
    """Largest |dF_e/dζ| (N/m) of the ramped DLVO force for 0 < ζ ≤ 5σ (0 if hamaker = 0)."""
    if hamaker <= 0:
        return 0.0
    c = constants or _dlvo.DLVOConstants()
    z = np.linspace(1e-4 * c.sigma, 5.0 * c.sigma, 40001)
    f = _dlvo._force_array(kind == "pair", z, float(hamaker), float(diameter), *c.as_tuple())
    return float(np.max(np.abs(np.diff(f) / np.diff(z))))


def choose_n_sub(ad_w: float, dt_lbm: float, diameter: float, v_scene: float,
                 hamaker_wall: float = 0.0, hamaker_pair: float = 0.0,
                 material: Material | None = None, constants=None,
                 steps_per_contact: int = 20, omega_dt_max: float = 1.0, n_sub_min: int = 1):
    """(n_sub, reason): sub-steps per LBM step of ``dt_lbm`` (s) for particles of ``diameter`` (m)
    at scene velocity ``v_scene`` (m/s), Hamaker constants in J. ``reason`` is
    ``"<bound>: <why>"`` with bound ∈ {paper, contact, dlvo_wall, dlvo_pair, none}."""
    mat = material or Material()
    for k, v in (("dt", dt_lbm), ("diameter", diameter), ("v_mean", v_scene)):
        if not (np.isfinite(v) and v > 0):
            raise ParameterError(k, f"must be > 0, got {v!r}")
    if ad_w < 0:
        raise ParameterError("Ad_w", f"must be >= 0, got {ad_w!r}")
    r = 0.5 * diameter
    m = sphere_mass(mat.density, r)
    cands = []
    if hamaker_wall > 0 or hamaker_pair > 0:
        if ad_w > 0:
            cands.append((paper_n_sub(ad_w), "paper", f"§2.3 rule at Ad_w = {ad_w:g}"))
    tc = min(hertz_contact_time(m, r, mat.y_eff, v_scene),
             hertz_contact_time(0.5 * m, 0.5 * r, mat.y_eff, v_scene))
    cands.append((int(math.ceil(steps_per_contact * dt_lbm / tc - 1e-12)), "contact",
                  f"t_c = {tc:.3e} s needs {steps_per_contact} steps per contact"))
    for kind, a, meff in (("wall", hamaker_wall, m), ("pair", hamaker_pair, 0.5 * m)):
        if a > 0:
            k = dlvo_stiffness(kind, a, diameter, constants)
            om = math.sqrt(k / meff)
            cands.append((int(math.ceil(om * dt_lbm / omega_dt_max - 1e-12)), f"dlvo_{kind}",
                          f"k = {k:.3e} N/m, omega = {om:.3e} 1/s, omega*dt <= {omega_dt_max:g}"))
    if n_sub_min > 1:
        cands.append((int(n_sub_min), "floor", f"the scene's n_sub_min {int(n_sub_min)}"))
    best = max(cands, key=lambda c: c[0])
    n = max(1, best[0])
    if best[0] <= 1 and all(c[0] <= 1 for c in cands):
        return 1, "none: every bound allows n_sub = 1 (" + "; ".join(f"{c[1]} {c[0]}" for c in cands) + ")"
    return n, f"{best[1]}: {best[2]} (" + "; ".join(f"{c[1]} {c[0]}" for c in cands) + ")"
