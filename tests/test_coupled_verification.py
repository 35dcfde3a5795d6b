"""Coupled LBM–DEM verification cases: solver/verification/coupled/.

Fast tests run coarse versions (d/δx = 6, small boxes, short horizons) and the formulas; the
paper-resolution cases (d/δx = 10) are ``@pytest.mark.slow``. Hydrodynamic torque is not applied
in any case (paper §2.2)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from solver import dlvo
from solver.trial.derive import mean_velocity_from_gradient, pressure_gradient
from solver.verification import coupled as C
from solver.verification.registry import cases


# ------------------------------------------------------------------ formulas
def test_lubrication_formula_2_11():
    # 6πρν ū (d/4)² / (ζ + η_e): at ζ = 0, ū = 1 m/s, d = 4 m, η_e = 1 m, ρν = 1 → 6π
    assert C.lubrication_force(1.0, 0.0, d=4.0, eta_e=1.0, rho_f=1.0, nu=1.0) == pytest.approx(6 * math.pi)
    # F_lub/F_St for symmetric approach (ū = 2u) equals (d/4)/(ζ + η_e)
    d, u, z = C.D, 0.01, 0.1 * C.D
    ratio = C.lubrication_force(2 * u, z, d, 0.034 * d) / C.stokes_drag(u, d)
    assert ratio == pytest.approx(0.25 / (0.1 + 0.034), rel=1e-12)


def test_binary_stokes_and_v0():
    # St_B = (1/9)(ρp/ρf) Δu d/ν
    assert C.binary_stokes(1.0, d=9.0, nu=1.0, density_ratio=2.0) == pytest.approx(2.0)
    # V0 from Ad_w inverts (2.6)
    v0 = C.v0_from_adhesion(18.0)
    fa = dlvo.max_adhesion_force("wall", 8.4e-21, C.D)
    assert fa / C.stokes_drag(v0) == pytest.approx(18.0)


def test_lever_ratio_and_gradient_units():
    # a/d = 0.1: √(2Ra − a²)/(R − a) with R = 0.5 → √0.09/0.4 = 0.75
    assert C.asperity_lever_ratio(0.1) == pytest.approx(math.sqrt(0.09) / 0.4)
    u = C.scene_units(C.D, 10)
    G = pressure_gradient(0.05, 1.8 * C.D, C.RHO_F, C.NU)
    G_lu = C.gradient_to_lu(G, u)
    # Poiseuille mean velocity in lattice units must equal ⟨v⟩ δt/δx
    w_lu = 18.0
    v_lu = G_lu * w_lu ** 2 / (12 * (1.0 / 6.0))
    assert v_lu == pytest.approx(mean_velocity_from_gradient(G, 1.8 * C.D, C.RHO_F, C.NU)
                                 * u.dt_si / u.dx_si, rel=1e-12)


def test_registry_coupled_group():
    names = {c.func.__name__: c.quick for c in cases("coupled")}
    for base in ("figure3a", "figure3b", "figure4", "figure5", "figure11"):
        assert names.get(base + "_fine") is False
    for base in ("figure3a", "figure3b", "figure4", "figure5"):
        assert names.get(base + "_quick") is True
    assert names.get("figure11_bracket") is False  # two ~10 s runs: full set only
    # a name ending in _quick is a promise: every such case is in the quick set
    assert all(quick for name, quick in names.items() if name.endswith("_quick"))


def test_lbm_parameters_pass_through():
    """tau / collision / precision reach the LBM: δt follows τ (ν* = (τ − ½)/3, so τ = 0.8 needs
    5/3 the steps of τ = 1 for the same physical time), f32 populations give the f64 drag to
    1e-5, and the drag in SI barely moves with τ (measured at d/δx = 6: F/F_St 1.562 at τ = 1,
    1.669 at τ = 0.8 — the PSM's τ-dependent effective radius; bound 10 %). Bad precision:
    one-line ParameterError naming the field."""
    u = 0.4 * C.NU / C.D
    f1, h1 = C.single_sphere_drag(u, 6, (6, 3, 3))
    f08, h08 = C.single_sphere_drag(u, 6, (6, 3, 3), tau=0.8)
    f32, _ = C.single_sphere_drag(u, 6, (6, 3, 3), precision="f32")
    assert C.scene_units(C.D, 6, tau=0.8).dt_si == pytest.approx(0.6 * C.scene_units(C.D, 6).dt_si)
    assert len(h08) / len(h1) == pytest.approx(5.0 / 3.0, rel=0.02)
    assert f32 == pytest.approx(f1, rel=1e-5)
    assert f08 == pytest.approx(f1, rel=0.10)
    with pytest.raises(ValueError, match="precision"):
        C.single_sphere_drag(u, 6, (6, 3, 3), precision="f16")


# ------------------------------------------------------------------ coarse cases (fast)
def test_figure4_coarse_equilibrium():
    """Figure 4 at d/δx = 6 in a 3d box: settles at 0.66σ ± 0.01σ, no residual fluid force."""
    r = C.figure4_in_fluid(resolution=6, box_d=3, t_end=40e-6)
    assert r.passed, r.details
    assert abs(r.value - 0.66) <= 0.01
    assert r.details["peak_to_peak_tail_sigma"] <= 0.01
    assert abs(r.details["final_hydro_force_over_Fg"]) < 1e-3


def test_figure3a_coarse_fluid_dissipates_rebound():
    """Figure 3(a) at d/δx = 6: St_B calibrated to 0.4 ± 10 %; after contact the gap reopens by
    less than 2 % of the distance a dry e = 0.8 rebound would cover in the same time. (The
    paper's criterion, gap ≤ 0.01 d, is the fine slow test: at d/δx = 6 the gap reopens by
    ≈ 0.015 d, which the quick record reports as not passed.)"""
    r = C.figure3a_quick()
    assert abs(r.details["St_B"] / 0.4 - 1) <= 0.1, r.details["calibration"]
    assert r.details["dry_rebound_distance_over_d"] > 1.0
    assert r.value <= 0.02 * r.details["dry_rebound_distance_over_d"], r.value
    assert r.details["min_gap_over_d"] < 0.0  # they did touch


def test_figure3b_coarse_force_rises_toward_contact():
    """Figure 3(b) at d/δx = 6: F/F_St > 1 and rising as the gap closes; the symmetric pair feels
    equal and opposite forces; the periodic-box drag exceeds the unbounded Stokes drag."""
    recs = C.figure3b_lubrication(resolution=6, box_d=(6, 3, 3), re_p=0.4, zeta0_d=1.0,
                                  zetas_d=(0.02, 0.1, 0.5))
    rows = recs[-1].details["table"]
    vals = [row["F_over_FSt"] for row in rows]  # ζ increasing
    assert all(v > 1.0 for v in vals)
    assert vals[0] > vals[1] > vals[2]
    assert recs[-1].details["F_St_over_unbounded"] > 1.0
    # the comparison with (2.11) is computed and reported (not checked) for every ζ
    assert all(np.isfinite(row["rel_error"]) for row in rows)
    assert all(r.report_only for r in recs if "_exact_" not in r.name)
    assert recs[-1].note.startswith("not reproduced")


def test_figure5_coarse_trapped_and_escaped():
    """Figure 5 in fluid (paper δt, 2d channel): Ad_w = 70 trapped, 4.5 escaped, n_sub = 8 matches
    the n_sub = 16 reference."""
    recs = C.figure5_quick()
    by = {r.details["Ad_w"]: r for r in recs}
    assert by[70.0].details["reference_outcome"] == "trapped"
    assert by[4.5].details["reference_outcome"] == "escaped"
    for r in recs:
        row8 = next(t for t in r.details["table"] if t["n_sub"] == 8)
        assert row8["match"], r.details["table"]
        assert r.passed


# ------------------------------------------------------------------ paper resolution (slow)
@pytest.mark.slow
def test_figure3a_fine():
    r = C.figure3a_fine()
    assert r.passed, {k: v for k, v in r.details.items() if not isinstance(v, list)}


@pytest.mark.slow
def test_figure3b_fine():
    """The reference is exact Stokes theory in the same periodic box: the nominal method is within
    10 % for ζ/d ≥ 0.5 (checked); below that the exact records report the method error. The
    paper's comparison (Stokes + (2.11), η_e/d = 0.034) is kept as report-only "not reproduced"
    records with the numbers (−18 % at ζ/d 0.01, +11 to +14 % at 0.1–0.2 at d/δx 10)."""
    recs = C.figure3b_fine()
    by = {r.name: r for r in recs}
    for zd in (0.5, 1.0):
        r = by[f"coupled_figure3b_N10_exact_zeta{zd:g}d"]
        assert r.passed and not r.report_only, (r.value, r.reference)
    for zd in (0.1, 0.2):
        r = by[f"coupled_figure3b_N10_exact_zeta{zd:g}d"]
        assert r.report_only and r.note.startswith("method error")
    paper = [r for r in recs if "_exact_" not in r.name]
    assert paper and all(r.report_only and r.note.startswith("not reproduced") for r in paper)
    # the single-sphere box drag: point-force periodic-array theory with the PSM's smaller
    # hydrodynamic radius (README: ≈ 0.19 δx at d/δx = 10); the inversion must land near it
    assert 0.1 < recs[-1].details["radius_deficit_over_dx"] < 0.3


@pytest.mark.slow
def test_figure3b_fine_tclb_reports_the_paper_codes_rule():
    """The paper's code's sharing rule in figure 3(b): records of their own names, all
    report-only against Stokes + (2.11); at ζ/d ≥ 0.5 within 10 % of exact theory like the
    nominal rule; the best-fit η_e/d in reading 1 (measured 0.0337; ours 0.037) within
    0.032-0.0355 (a regression band around the measured value, clear of ours)."""
    recs = C.figure3b_fine_tclb()
    by = {r.name: r for r in recs}
    assert all("_tclb_" in r.name for r in recs)
    for zd in (0.5, 1.0):
        assert by[f"coupled_figure3b_N10_tclb_exact_zeta{zd:g}d"].passed
    fit = recs[-1].details["eta_e_best_fit"]["box_F_St"]["eta_e_over_d"]
    assert 0.032 < fit < 0.0355, fit


@pytest.mark.slow
def test_figure4_fine():
    r = C.figure4_fine()
    assert r.passed, {k: v for k, v in r.details.items() if not isinstance(v, list)}


@pytest.mark.slow
def test_figure5_fine():
    recs = C.figure5_fine()
    for r in recs:
        assert r.passed, (r.name, r.details["table"])


@pytest.mark.slow
def test_figure11_bracket():
    r = C.figure11_bracket()
    assert r.passed, r.details


@pytest.mark.slow
def test_figure11_fine():
    recs = C.figure11_fine()
    for r in recs:
        assert r.passed, (r.name, r.value, {k: v for k, v in r.details.items() if k != "rows"})
