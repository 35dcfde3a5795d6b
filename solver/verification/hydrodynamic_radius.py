"""Calibrated hydrodynamic radius of the PSM sphere (docs/design.md, "hydrodynamic radius").

The PSM sphere (B2 weighting, NEBB solid operator, linear ε) acts hydrodynamically smaller than
the radius it is mapped with, by δ ≈ 0.02 + 0.81/a δx at BGK τ = 1 and more at larger τ
(:func:`solver.verification.sphere_array.sphere_drag`). That is the method's error, kept by the ``paper``
tier. The ``calibrated`` option maps each particle into the lattice with R + ΔR instead, ΔR chosen
so that the lattice sphere's hydrodynamic radius is R; contacts, DLVO, injection, φ̄ and D̄ keep R.

ΔR per configuration (d/δx, collision, τ) comes from a dilute simple cubic array (Zick & Homsy
1982 at c = 0.027, whose K(c) the Sangani–Acrivos/Hasimoto series inverts for the radius,
:func:`solver.verification.sphere_array.hydrodynamic_radius`): the root of a_h(a + ΔR) = a, by secant
steps from ΔR = a − a_h of the nominal sphere. One run is not enough because the deficit itself
falls with the mapped radius (∂δ/∂a ≈ −0.81/a²: at d/δx 6 and 8 the one-run value overshoots by
≈ 0.02 δx, ≈ 2–3 % in K at c = 0.125); each further run starts from the previous one's steady
flow and costs seconds. ``clog calibrate`` writes the results into the committed table
``clogcampaign/data/hydrodynamic_radius.json``; the solver receives the number (no I/O here).

Verification cases (registered, group ``lbm`` / ``coupled``) compute their ΔR with the same
:func:`calibrate` (deterministic, cached per process), so they check the procedure that made the
table; a test checks that the table holds the value :func:`calibrate` gives.
"""
from __future__ import annotations

import functools
import time

import numpy as np

from solver.errors import ParameterError
from . import accuracy as _acc
from .sphere_array import ZICK_HOMSY_SC, sphere_array_fluid, sphere_drag
from .registry import Record, register

#: solid fraction of the calibration array (the most dilute Zick & Homsy value)
CALIBRATION_C = 0.027
#: the calibration stops when the lattice sphere's hydrodynamic radius is within this of a (δx)
CALIBRATION_TOL_LU = 1e-3
#: at most this many runs per configuration
CALIBRATION_MAX_RUNS = 5
#: steady-state criterion of the calibration runs (relative change of U per 100 steps)
CALIBRATION_RTOL = 1e-7


def config_key(resolution: int, collision: str, tau: float) -> str:
    """Table key of a configuration, e.g. ``d10_bgk_tau1`` (precision does not enter: f32 and
    f64 drag agree to 1e-5)."""
    return f"d{int(resolution)}_{collision}_tau{float(tau):g}"


def calibration_grid() -> list[tuple[int, str, float]]:
    """Every (d/δx, collision, τ) of the accuracy grid (:mod:`solver.verification.accuracy`)."""
    return [(int(r), c, float(t)) for c, t in _acc.COLLISIONS for r in _acc.RESOLUTIONS]


def calibrate(resolution: int, collision: str = "bgk", tau: float = 1.0,
              c: float = CALIBRATION_C, tol_lu: float = CALIBRATION_TOL_LU,
              max_runs: int = CALIBRATION_MAX_RUNS, rtol_steady: float = CALIBRATION_RTOL) -> dict:
    """ΔR (δx) of one configuration: the radius offset with which the PSM sphere, mapped with
    a + ΔR in the simple cubic array at solid fraction ``c``, has hydrodynamic radius a.

    Root of r(ΔR) = a_h(a + ΔR) − a: first ΔR_1 = a − a_h(a) (the nominal deficit), then secant
    steps, each run continuing from the previous steady flow, until a run measures |r| ≤
    ``tol_lu``; the tabulated ΔR is that run's (measured, not extrapolated). Raises RuntimeError
    when ``max_runs`` runs do not get there. Returns {"resolution", "collision", "tau", "c",
    "delta_R_lu", "residual_lu" (r at the tabulated ΔR), "L", "a_lu", "K_nominal",
    "K_calibrated", "K_reference", "runs": [{"radius_offset_lu", "K", "rel_error",
    "a_hydrodynamic_lu", "residual_lu", "steps"}], "wall_s"}."""
    if collision not in ("bgk", "trt"):
        raise ParameterError("collision", f"must be 'bgk' or 'trt', got {collision!r}")
    if int(max_runs) < 2:
        raise ParameterError("max_runs", f"must be ≥ 2, got {max_runs!r}")
    if c not in ZICK_HOMSY_SC:
        raise ParameterError("c", f"must be one of {sorted(ZICK_HOMSY_SC)}, got {c!r}")
    t0 = time.perf_counter()
    fl = sphere_array_fluid(c, resolution, tau, collision)
    xs, rs, runs = [], [], []
    x = 0.0
    for _ in range(int(max_runs)):
        r = sphere_drag(c, resolution, tau, collision, radius_offset=x, fluid=fl,
                        rtol_steady=rtol_steady)
        a, ah = r.details["a"], r.details["a_hydrodynamic"]
        if not np.isfinite(ah):
            raise RuntimeError(f"{config_key(resolution, collision, tau)}: no hydrodynamic radius "
                               f"within 0.5a–1.2a for K = {r.value:.4g}")
        res = ah - a
        runs.append({"radius_offset_lu": x, "K": r.value, "rel_error": r.details["rel_error"],
                     "a_hydrodynamic_lu": ah, "residual_lu": res, "steps": r.details["steps"]})
        xs.append(x)
        rs.append(res)
        if abs(res) <= tol_lu:
            break
        x = x - res if len(xs) == 1 else x - res * (xs[-1] - xs[-2]) / (rs[-1] - rs[-2])
    else:
        raise RuntimeError(f"{config_key(resolution, collision, tau)}: |a_h − a| = {abs(rs[-1]):.2g} "
                           f"δx after {max_runs} runs (tolerance {tol_lu:g})")
    return {"resolution": int(resolution), "collision": collision, "tau": float(tau), "c": c,
            "delta_R_lu": xs[-1], "residual_lu": rs[-1], "L": r.details["L"], "a_lu": a,
            "K_nominal": runs[0]["K"], "K_calibrated": runs[-1]["K"], "K_reference": r.reference,
            "runs": runs, "wall_s": time.perf_counter() - t0}


@functools.lru_cache(maxsize=None)
def calibrated_offset(resolution: int, collision: str = "bgk", tau: float = 1.0) -> float:
    """ΔR (δx) of :func:`calibrate` for this configuration, computed once per process (the
    verification cases' source of ΔR; trials get it from the committed table)."""
    return calibrate(int(resolution), collision, float(tau))["delta_R_lu"]


# ----------------------------------------------------------------------------------------------
# verification of the calibrated mode
# ----------------------------------------------------------------------------------------------
#: targets of the calibrated mode (docs/design.md): Zick & Homsy within 3 % for every tabulated c at
#: d/δx 6, 8, 10 (BGK τ 1); figure 3(b) within 10 % of exact theory from ζ/d 0.1 at d/δx 8, 10
CALIBRATED_TOL = 0.03
CALIBRATED_EXACT_FROM_D = 0.1


def zick_homsy_calibrated(resolution: int, cs=None, collision: str = "bgk", tau: float = 1.0,
                          tol: float = CALIBRATED_TOL) -> list[Record]:
    """Zick & Homsy with the calibrated hydrodynamic radius: one Record per c (value K,
    tolerance ``tol`` relative, the sphere mapped with a + ΔR, ΔR from :func:`calibrated_offset`),
    plus a report-only summary of the ΔR each c alone would need (ΔR + a − a_h(c)): their spread
    and mid-range (the best single ΔR in the max-norm of the radius error)."""
    cs = sorted(ZICK_HOMSY_SC) if cs is None else list(cs)
    off = calibrated_offset(resolution, collision, tau)
    out, need = [], {}
    for c in cs:
        r = sphere_drag(c, resolution, tau, collision, tol=tol, radius_offset=off)
        need[c] = off + r.details["a"] - r.details["a_hydrodynamic"]
        r.note = (f"calibrated (ΔR {off:+.3f} δx): {100 * r.details['rel_error']:+.1f} %; "
                  f"this c alone would need ΔR {need[c]:+.3f} δx")
        r.details["delta_R_needed_lu"] = need[c]
        out.append(r)
    vals = np.array(list(need.values()))
    best, worst = _best_single_offset(list(need), [r.details["a"] for r in out], vals)
    out.append(Record(f"zick_homsy_calibrated_d{resolution}_spread", "lbm",
                      float(vals.max() - vals.min()), 0.0, 0.0, "δx (spread of ΔR over c)", True,
                      {"delta_R_lu": off, "delta_R_needed_lu": {f"{c:g}": v for c, v in need.items()},
                       "best_single_delta_R_lu": best, "predicted_worst_rel_error_at_best": worst,
                       "collision": collision, "tau": tau},
                      report_only=True,
                      note=f"ΔR needed per c {', '.join(f'{v:+.3f}' for v in vals)} δx (c "
                           f"{', '.join(f'{c:g}' for c in need)}); table ΔR {off:+.3f}; best single "
                           f"ΔR {best:+.3f} (predicted worst K error {100 * worst:.1f} %)"))
    return out


def _best_single_offset(cs, a, needed):
    """The single ΔR minimising the worst |K/K_ZH − 1| over c, predicted linearly: a sphere whose
    hydrodynamic radius is off by Δa gives K/K_ZH − 1 ≈ S_c Δa/a with S_c = 1 + 3 dlnK/dlnc
    (K(c_h) a_h/a, :func:`solver.verification.sphere_array.hydrodynamic_radius`; dlnK/dlnc from the
    Sangani–Acrivos series), and at ΔR = x the radius is off by x − need_c. Returns (ΔR,
    predicted worst |error|) from a scan at 1e-4 δx."""
    from .sphere_array import _k_series_sc
    cs = np.asarray(cs, float)
    h = 1e-4
    dlnk = np.array([(np.log(_k_series_sc(c * (1 + h))) - np.log(_k_series_sc(c * (1 - h)))) / (2 * h)
                     for c in cs])
    sens = (1.0 + 3.0 * dlnk) / np.asarray(a, float)
    need = np.asarray(needed, float)
    xs = np.arange(need.min() - 0.05, need.max() + 0.05, 1e-4)
    worst = np.max(np.abs(sens[None, :] * (xs[:, None] - need[None, :])), axis=1)
    i = int(np.argmin(worst))
    return float(xs[i]), float(worst[i])


@register("lbm", quick=True)
def zick_homsy_calibrated_quick() -> list[Record]:
    """Calibrated hydrodynamic radius, quick: c = 0.125 at d/δx 6 (BGK τ 1) within 3 %."""
    return zick_homsy_calibrated(6, cs=(0.125,))[:1]


@register("lbm", quick=False)
def zick_homsy_calibrated_cases() -> list[Record]:
    """Calibrated hydrodynamic radius: every tabulated c at d/δx 6, 8, 10 (BGK τ 1) within 3 %."""
    out = []
    for d in (6, 8, 10):
        out.extend(zick_homsy_calibrated(d))
    return out


def _coupled():
    from . import coupled
    return coupled


@register("coupled", quick=False)
def figure3b_calibrated() -> list[Record]:
    """Figure 3(b) with the calibrated radius at d/δx 8 and 10 (10d × 5d × 5d): within 10 % of
    exact Stokes theory in the box for ζ/d ≥ 0.1."""
    out = []
    for n in (8, 10):
        out.extend(_coupled().figure3b_lubrication(
            resolution=n, exact_check_from_d=CALIBRATED_EXACT_FROM_D,
            radius_offset_lu=calibrated_offset(n)))
    return out


@register("coupled", quick=False)
def figure3a_calibrated() -> Record:
    """Figure 3(a) (no rebound at St_B 0.4) with the calibrated radius at d/δx 10, 10d × 5d × 5d."""
    return _coupled().figure3a_rebound(radius_offset_lu=calibrated_offset(10))


@register("coupled", quick=True)
def figure4_calibrated_quick() -> Record:
    """Figure 4 in fluid with the calibrated radius, d/δx 6, 3d box, 40 µs: ζ = 0.66σ ± 0.01σ as
    nominal (the equilibrium is set by DLVO and the pull; the fluid only damps)."""
    return _coupled().figure4_in_fluid(resolution=6, box_d=3, t_end=40e-6,
                                       radius_offset_lu=calibrated_offset(6))
