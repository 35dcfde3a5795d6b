"""n_sub choice (paper floor + contact-time and DLVO-curvature bounds), figure 5 and the hard
cases at the paper scene's LBM step (d = 5 µm, d/δx = 10, ν* = 1/6, water: δt = 4.17e-8 s)."""
import math

import pytest

from solver import dlvo
from solver.dem import choose_n_sub, paper_n_sub
from solver.dem.substep import dlvo_stiffness
from solver.errors import ParameterError
from solver.verification import dem as V

DT = V.lbm_dt()


def test_lbm_dt_of_paper_scene():
    assert DT == pytest.approx((1 / 6) * (0.5e-6) ** 2 / 1e-6, rel=1e-14)


@pytest.mark.parametrize("ad,n", [(0.5, 8), (4.5, 8), (9, 8), (18, 7), (39.5, 5), (60, 3), (70, 1), (500, 1)])
def test_paper_rule(ad, n):
    """§2.3: 8 for Ad_w ≤ 9, 1 for Ad_w ≥ 70, linear between (rounded up)."""
    assert paper_n_sub(ad) == n


def test_no_dlvo_no_substeps():
    n, reason = choose_n_sub(0.0, DT, 5e-6, 0.05)
    assert n == 1 and reason.startswith("none")


def test_dlvo_curvature_bound_names_itself():
    """A132 = 18.7e-21 J: k_max ≈ 1.07e3 N/m at ζ = 0.6σ ⇒ ω δt = 2.85 at n_sub = 1 ⇒ 3 (ω δt ≤ 1)."""
    k = dlvo_stiffness("wall", 18.7e-21, 5e-6)
    assert k == pytest.approx(1.07e3, rel=0.01)
    n, reason = choose_n_sub(70.0, DT, 5e-6, 0.013, hamaker_wall=18.7e-21)
    assert n == 3 and reason.startswith("dlvo_wall")
    n, reason = choose_n_sub(9.0, DT, 5e-6, 0.013, hamaker_wall=18.7e-21)
    assert n == 8 and reason.startswith("paper")


def test_contact_bound():
    """20 steps per Hertz contact: a stiff material at high speed needs sub-steps."""
    from solver.dem import Material, hertz_contact_time

    mat = Material(youngs_modulus=5e9)
    n, reason = choose_n_sub(0.0, DT, 5e-6, 1.0, material=mat)
    m = mat.density * math.pi * (5e-6) ** 3 / 6
    tc = hertz_contact_time(m / 2, 1.25e-6, mat.y_eff, 1.0)
    assert reason.startswith("contact") and n == math.ceil(20 * DT / tc)


def test_the_scene_floor_sets_n_sub_only_above_the_bounds():
    """n_sub_min (an ablation: 8 is §2.3's rule read for Ad_w = 0): it sets n_sub where it is
    above every bound and names itself; below them the bounds decide as before."""
    assert choose_n_sub(0.0, DT, 5e-6, 0.05, n_sub_min=1) == choose_n_sub(0.0, DT, 5e-6, 0.05)
    n, reason = choose_n_sub(0.0, DT, 5e-6, 0.05, n_sub_min=8)
    assert n == 8 and reason.startswith("floor: the scene's n_sub_min 8")
    n, reason = choose_n_sub(70.0, DT, 5e-6, 0.013, hamaker_wall=18.7e-21, n_sub_min=2)
    assert n == 3 and reason.startswith("dlvo_wall")


def test_bad_n_sub_input():
    with pytest.raises(ParameterError):
        choose_n_sub(-1.0, DT, 5e-6, 0.05)
    with pytest.raises(ParameterError):
        choose_n_sub(10.0, DT, 0.0, 0.05)


@pytest.fixture(scope="module")
def fig5():
    return {r.details["Ad_w"]: r for r in V.figure5()}


def test_figure5_chosen_n_sub_reproduces_high_resolution(fig5):
    """At every Ad_w the chosen n_sub gives the n_sub = 100 outcome (trapped/escaped); away from
    the capture threshold also its trajectory to 5 % (relative to the curve's range). At the
    threshold (Ad_w = 32) the error at the chosen n_sub = 6 is 38 % of the range, falling to
    1.3 % at n_sub = 32 (the bounce timing in the well) — reported, not hidden."""
    for ad, r in fig5.items():
        assert r.passed, (ad, r.details["n_sub_chosen"], r.details["table"])
        if ad != 32.0:
            assert r.details["error_chosen"] <= 0.05, (ad, r.details["error_chosen"])
    row32 = {row["n_sub"]: row for row in fig5[32.0].details["table"]}
    assert row32[32]["error"] <= 0.05


def test_figure5_pattern(fig5):
    """Agreement with the paper: Ad_w = 70 trapped with n_sub = 1 adequate; 9 and 4.5 escape.
    Disagreement (documented): with a Stokes-drag stand-in the rebound is not damped by the
    fluid, so at Ad_w = 18 the particle escapes at n_sub = 100 (paper: trapped). The paper's
    Ad_w = 18 pattern — trapped at high resolution, escapes at n_sub = 1 — appears here at
    Ad_w = 32, the stand-alone capture threshold."""
    t = lambda ad, ns: next(row for row in fig5[ad].details["table"] if row["n_sub"] == ns)
    assert t(70.0, 100)["trapped"] and t(70.0, 1)["match"]
    assert not t(9.0, 100)["trapped"] and not t(4.5, 100)["trapped"]
    assert not t(18.0, 100)["trapped"]
    assert t(32.0, 100)["trapped"] and not t(32.0, 1)["trapped"]
    assert all(t(32.0, ns)["trapped"] for ns in (3, 4, 8))


def test_plot_figure5(fig5, tmp_path):
    from analysis.verification_plots import plot_figure5

    paths = plot_figure5(list(fig5.values()), tmp_path)
    assert len(paths) == len(fig5) and all(p.endswith(".png") for p in paths)


@pytest.fixture(scope="module")
def hard():
    return {r.name: r for r in V.hard_cases()}


def test_hard_cases_bounded_at_chosen_n_sub(hard):
    """10⁵ LBM steps at the chosen n_sub (3): no NaN, stays in the well, energy growth ≤ 1e-3 of
    the well depth, for resting, pulled (0.6 F_a) and pressed (10 F_a) particles."""
    for name, r in hard.items():
        assert r.details["n_sub"] == 3
        assert r.passed, (name, r.value, r.details)


def test_hard_case_below_bound_goes_wrong(hard):
    """Below the bound (n_sub = 1, ω δt = 2.85 > 2): the particle held against 0.6 F_a gains
    energy and is thrown out of the primary minimum (detaches) although physically bound."""
    below = hard["hard_pull0.6"].details["below_bound_n_sub1"]
    assert below["zeta_max_sigma"] > 100
    assert below["energy_growth_J"] > 0.01 * below["depth_J"]
