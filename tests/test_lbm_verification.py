"""LBM verification cases (solver/verification/lbm.py and sphere_array.py). Each test states its tolerance and asserts against the analytic or
Zick & Homsy (1982) reference. Fine resolutions are marked slow."""
import numpy as np
import pytest

from solver.verification import lbm as V
from solver.verification import sphere_array as S
from solver.verification.registry import cases


def test_cases_registered():
    names = {c.func.__name__ for c in cases("lbm")}
    assert {"poiseuille_cases", "zick_homsy_quick", "zick_homsy_cases", "mass_conservation",
            "force_balance", "galilean_sphere", "moving_sphere_force",
            "zick_homsy_convergence", "lbmpy_crosscheck", "zick_homsy_calibrated_quick",
            "zick_homsy_calibrated_cases"} <= names


@pytest.mark.parametrize("collision,tau", [("bgk", 1.0), ("bgk", 0.8), ("trt", 0.6), ("trt", 1.0),
                                           ("trt", 1.5), ("trt", 2.5)])
def test_poiseuille_mean_velocity(collision, tau):
    # tolerance: 1 % on the mean velocity vs G w²/(12ρν), w = 18 δx
    r = V.poiseuille(18, tau, collision)
    assert r.tolerance == 0.01
    assert abs(r.value / r.reference - 1) <= 0.01, r
    if collision == "trt":  # Λ = 3/16 makes the parabola exact at the nodes
        assert r.details["profile_L2"] < 1e-8
    # and the error is the method's exact discrete one, (8Λ − 1)/w² (Λ ¼ at BGK τ 1, 0.09 at
    # BGK τ 0.8, 3/16 for TRT): within 1e-9, what the steady-state criterion (1e-10 of the mean
    # per 1000 steps) leaves of the approach to steady state
    assert r.details["signed_error"] == pytest.approx(r.details["exact_error"], abs=1e-9)


@pytest.mark.parametrize("width,collision,tau", [(9, "bgk", 1.0), (11, "trt", 0.8)])
def test_poiseuille_error_is_the_exact_discrete_one_at_tier_widths(width, collision, tau):
    # the screening widths (w = round(1.8·5), round(1.8·6)): the error of the accuracy grid's
    # Poiseuille case is (8Λ − 1)/w² exactly (1/81 and 1/242), within 1e-9 as above
    r = V.poiseuille(width, tau, collision)
    assert r.details["exact_error"] == pytest.approx({9: 1 / 81, 11: 1 / 242}[width], rel=1e-12)
    assert r.details["signed_error"] == pytest.approx(r.details["exact_error"], abs=1e-9)


def test_force_balance():
    # tolerance: 0.5 % between the wall force (momentum exchange) and the total body force
    r = V.force_balance()
    assert abs(r.value / r.reference - 1) <= 0.005, r


def test_mass_conservation_f64():
    # tolerance: relative drift ≤ steps × ε_float64 over 10⁴ steps (round-off)
    r = V.mass_conservation(10_000, np.float64)
    assert r.value <= 10_000 * np.finfo(np.float64).eps, r


def test_mass_conservation_f32():
    # tolerance: relative drift ≤ 1e-5 over 2000 steps for float32 populations (f − w stored)
    r = V.mass_conservation(2_000, np.float32)
    assert r.value <= 1e-5, r


def test_galilean_sphere_no_drag():
    # tolerance: |F| ≤ 1e-9 of the Stokes drag at the same speed (round-off)
    r = V.galilean_sphere()
    assert r.value <= 1e-9, r


def test_moving_sphere_no_spikes():
    # tolerance: max |F − ⟨F⟩| ≤ 5 % of ⟨F⟩ over 4 node crossings
    r = V.moving_sphere_force()
    assert r.value <= 0.05, r


def test_sphere_drag_force_balance_and_steady():
    # tolerances: at steady state the PSM force on the sphere equals the force the (1 − B)-weighted
    # forcing injects, G Σ(1 − B), to 1e-6 relative; U changes < 1e-5 over the last 10 % of steps
    r = S.sphere_drag(0.125, 6)
    assert abs(r.details["force_balance"]) <= 1e-6, r
    assert abs(r.details["steady_change"]) <= 1e-5, r
    # the definitions of F and U move K by a few per cent, not by the deficit
    assert abs(r.details["K_momentum_exchange"] / r.value - 1) <= 0.03, r
    assert abs(r.details["K_mean_u"] / r.value - 1) <= 0.05, r


_D10 = {}


def _nominal_d10(c):
    """The registered nominal record at d/δx 10 (computed once per test session)."""
    if c not in _D10:
        _D10[c] = S._nominal(c, 10)
    return _D10[c]


# c = 0.125 and 0.216 have the smallest boxes (16³, 13³): fast; 0.027 and 0.064 are slow
_FAST_C = [0.125, 0.216]
_SLOW_C = [pytest.param(c, marks=pytest.mark.slow) for c in (0.027, 0.064)]


@pytest.mark.parametrize("c", _FAST_C + _SLOW_C)
def test_nominal_method_within_20_percent_at_d10_recorded_as_method_error(c):
    # the decision (docs/design.md): the nominal PSM (B2, NEBB, linear ε, BGK τ 1) at d/δx 10 is
    # the paper's method; its Zick & Homsy error must be within 20 % and is reported as the
    # method's error (measured −6.4 % at c = 0.027 to −18 % at 0.216)
    r = _nominal_d10(c)
    assert r.tolerance == S.METHOD_TOL == 0.20
    assert abs(r.value / S.ZICK_HOMSY_SC[c] - 1) <= 0.20, r
    assert r.passed and not r.report_only
    assert r.note.startswith("method error ") and f"{100 * r.details['rel_error']:+.1f} %" in r.note


@pytest.mark.parametrize("c", _FAST_C + _SLOW_C)
def test_regression_nominal_method_error_moves_less_than_1_point(c):
    """Regression test: the nominal method's Zick & Homsy error at d/δx 10 is pinned
    (S.NOMINAL_ERROR_D10); a change that moves it by more than 1 percentage point fails here and
    must say why (the paper tier keeps the paper's method)."""
    r = _nominal_d10(c)
    pinned = S.NOMINAL_ERROR_D10[c]
    assert pinned is not None
    assert abs(r.details["rel_error"] - pinned) <= S.REGRESSION_SHIFT == 0.01, (r.details["rel_error"], pinned)
    assert r.details["shift_from_recorded"] == pytest.approx(r.details["rel_error"] - pinned)


@pytest.mark.slow
def test_poiseuille_ridged_cell_runs():
    # the full test cell at N = 10 runs and stays finite (no reference; smoke test)
    from solver.lbm import geometry
    from solver.lbm.fluid import Fluid
    g = geometry.test_cell()
    fl = Fluid(g.shape, 1.0, collision="bgk", body_force=1e-6, solid=g.solid)
    fl.step(200)
    rho, u = fl.fields()
    assert np.isfinite(u).all()


@pytest.mark.slow
def test_zick_homsy_converges_at_order_at_least_1_5():
    # the decision: observed order of the nominal K error ≥ 1.5 over d/δx 6–20 (a
    # resolution-independent error, i.e. a bug, would give ≈ 0), and the error falls monotonically
    r = S.zick_homsy_convergence(0.125, (6, 8, 10, 12, 14, 16, 20))
    errs = np.abs(r.details["rel_errors"])
    assert np.all(np.diff(errs) < 0), r
    assert r.value >= 1.5 and r.passed, r
