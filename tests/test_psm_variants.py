"""The PSM weighting (B2, B1) and solid-operator (NEBB, SC3) variants: the fused SC3 node equals
its operator composition, every variant runs and conserves mass, a fully covered moving solid
carries the fluid at u_s, the paper tier refuses a variant in one line, a variant trial runs on a
small box, and regression tests pin the sphere-array drag of the default and of B1 + SC3 at
d/δx 6 (seconds each)."""
from __future__ import annotations

import numpy as np
import pytest
from click.testing import CliRunner

from clogcampaign.cli import main
from solver.errors import ParameterError
from solver.lbm.equilibrium import equilibrium
from solver.lbm.fluid import Fluid
from solver.lbm.lattice import C, Q, W, trt_tau_minus
from solver.lbm.psm import b_weight, psm_weight, sphere_fields

VARIANTS = [("B2", "nebb"), ("B1", "nebb"), ("B2", "sc3"), ("B1", "sc3")]


def test_weightings_follow_their_definitions():
    for eps in (0.0, 0.3, 0.7, 1.0):
        assert psm_weight(eps, 1.0, 1) == eps                       # B1: B = ε
        assert psm_weight(eps, 0.8, 2) == b_weight(eps, 0.8)        # B2 (the default)
    assert b_weight(0.5, 1.0) == pytest.approx(0.25)                # ε(τ−½)/((1−ε)+(τ−½)) = ¼
    assert b_weight(0.5, 0.6) == pytest.approx(0.05 / 0.6)
    with pytest.raises(ParameterError, match="psm_weighting"):
        sphere_fields((8, 8, 8), [(4, 4, 4)], 2.0, 1.0, weighting="B3")


def test_fused_sc3_node_equals_operator_composition():
    """kernels_sc3.node_psm (pair-wise fused, shifted storage) = f + (1 − B)(Ω_TRT + S_Guo) +
    B Ω^s_SC3 composed from the per-equation functions; force −B Σ Ω^s c; the SC3 Ω^s conserves
    mass (Σ Ω^s = 0)."""
    from solver.lbm import kernels_sc3
    from solver.lbm.collision import moments, collide_trt
    from solver.lbm.forcing import guo_source
    from solver.lbm.psm_node import psm_sc3, momentum_of
    rng = np.random.default_rng(5)
    omega_plus, omega_minus = 1 / 0.8, 1 / trt_tau_minus(0.8)
    F = np.array([1e-5, -2e-5, 3e-5])
    for _ in range(5):
        f = W * (1.0 + 0.02 * rng.standard_normal(Q)) + 0.01 * W * (C @ rng.standard_normal(3))
        b, us = rng.uniform(0.05, 1.0), 0.02 * rng.standard_normal(3)
        rho, jx, jy, jz = moments(tuple(f))
        u = (np.array([jx, jy, jz]) + 0.5 * F) / rho
        o = np.array(collide_trt(tuple(f), equilibrium(rho, *u), omega_plus, omega_minus))
        s = np.array(guo_source(*u, *F, omega_plus, omega_minus))
        q = np.array(psm_sc3(tuple(f), equilibrium(rho, *us)))
        assert abs(q.sum()) < 1e-15
        # the definition, direction by direction: [f_ī − f^eq_ī(u_s)] − [f_i − f^eq_i(u_s)]
        feqs = np.array(equilibrium(rho, *us))
        from solver.lbm.lattice import OPP
        assert np.abs(q - ((f[OPP] - feqs[OPP]) - (f - feqs))).max() < 1e-16
        ref = f + (1 - b) * (o + s) + b * q
        fref = -b * np.array(momentum_of(tuple(q)))
        for dt, weight_shift, tol in ((np.float64, 0.0, 1e-15), (np.float32, 1.0, 2e-8)):
            T = np.dtype(dt).type
            st = tuple(T(v) for v in f - weight_shift * W)
            out = kernels_sc3.node_psm(st, *(T(v) for v in F), T(omega_plus), T(omega_minus), b,
                                       *us, False, T(weight_shift))
            assert all(float(T(v)) == v for v in out[:Q])
            post = np.array(out[:Q], dtype=np.float64) + weight_shift * W
            assert np.abs(post - ref).max() < tol, (dt, np.abs(post - ref).max())
            assert np.abs(np.array(out[Q:], dtype=np.float64) - fref).max() < tol * 10, dt


def _slab(weighting, operator):
    """Periodic 12 × 6 × 6 box, BGK τ 1, rest; x = 2..9 fully covered (ε = 1) by a solid moving
    at u_s = (0, −0.004, 0.01)."""
    n = 12
    fl = Fluid((n, 6, 6), 1.0, collision="bgk", psm=True, solid_operator=operator,
               weighting=weighting)
    eps = np.zeros(fl.shape)
    eps[2:10] = 1.0
    us = np.zeros((3,) + fl.shape)
    us[1, 2:10] = -0.004
    us[2, 2:10] = 0.01
    fl.set_psm(eps=eps, us=us)
    return fl


@pytest.mark.parametrize("weighting,operator", VARIANTS)
def test_variant_runs_and_conserves_mass(weighting, operator):
    """A moving sphere in a periodic box with a body force: 100 steps, finite, mass to round-off."""
    fl = Fluid((14, 14, 14), 1.0, collision="bgk", psm=True, body_force=1e-6,
               solid_operator=operator, weighting=weighting)
    _, B, us = sphere_fields(fl.shape, [(7.0, 7.0, 7.0)], 3.3, 1.0, velocities=[(0.0, 0.002, -0.005)],
                             weighting=weighting)
    fl.set_psm(B=B, us=us)
    fl.step(2)
    m0 = fl.total_mass()
    fl.step(100)
    rho, u = fl.fields()
    assert np.isfinite(u).all() and np.isfinite(fl.psm_force()).all()
    # Σ Ω^s = 0 for every operator: the mass changes only by the fast-math kernels' round-off
    # (measured 1.5e-13 relative over these 100 steps, the default's as the variants')
    assert abs(fl.total_mass() / m0 - 1.0) < 1e-12
    assert fl.solid_operator == operator and fl.weighting == weighting


@pytest.mark.parametrize("weighting,operator", VARIANTS)
def test_fully_covered_moving_solid_carries_the_fluid_at_its_velocity(weighting, operator):
    """Inside the ε = 1 region (B = 1 for both weightings) the fluid moves with u_s. NEBB gives
    u = u_s at every step; SC3 reflects the velocity relative to the solid (its post-collision
    momentum is 2ρu_s − j), so u alternates about u_s and the mean of two consecutive steps is u_s."""
    fl = _slab(weighting, operator)
    fl.step(2)
    m0 = fl.total_mass()
    fl.step(198)
    _, u1 = fl.fields()
    fl.step(1)
    _, u2 = fl.fields()
    inner = slice(4, 8)                      # 2 nodes inside the covered slab's faces
    want = np.array([0.0, -0.004, 0.01])
    for a in range(3):
        mean = 0.5 * (u1[a, inner] + u2[a, inner])
        assert np.abs(mean - want[a]).max() < 1e-10, (a, np.abs(mean - want[a]).max())
        if operator == "nebb":
            assert np.abs(u1[a, inner] - want[a]).max() < 1e-10
    if operator == "sc3":
        assert np.abs(u1[2, inner] - 0.01).max() > 1e-3          # the alternation is real
    assert abs(fl.total_mass() / m0 - 1.0) < 1e-12


def test_solid_operator_and_weighting_are_checked():
    with pytest.raises(ParameterError, match="solid_operator"):
        Fluid((4, 4, 4), 1.0, psm=True, solid_operator="sc2")
    with pytest.raises(ParameterError, match="psm_weighting"):
        Fluid((4, 4, 4), 1.0, psm=True, weighting="b1")
    with pytest.raises(ParameterError, match="superposition"):
        Fluid((4, 4, 4), 1.0, psm=True, superposition=True, solid_operator="sc3")


# ------------------------------------------------------------------ scene, campaign, trial
def _small_scene(**kw):
    from solver.trial.run import Scene
    base = dict(w_d=1.8, phi=0.3, St=0.3, Ad_w=4.0, Ad_p=1.0, resolution=6, h_d=3.0, l_d=6.0,
                ridge_count=1, stop_D=3.0)
    base.update(kw)
    return Scene(**base)


def test_scene_refuses_a_variant_under_a_named_tier():
    with pytest.raises(ParameterError, match="solid_operator.*paper"):
        _small_scene(resolution=10, fidelity="paper", solid_operator="sc3")
    with pytest.raises(ParameterError, match="psm_weighting.*screening"):
        _small_scene(fidelity="screening", psm_weighting="B1")
    with pytest.raises(ParameterError, match="solid_operator"):
        _small_scene(solid_operator="superposition")      # a Fluid option, not a scene one
    sc = _small_scene(solid_operator="sc3")
    assert sc.fidelity == "custom" and _small_scene().fidelity == "screening"


def test_b1_trial_runs_on_a_small_box():
    from solver.trial.run import Trial
    tr = Trial(_small_scene(psm_weighting="B1"), 7)
    res = tr.run()
    assert res.status == "done", res.failure_reason
    assert res.provenance["psm_weighting"] == "B1" and res.provenance["solid_operator"] == "nebb"
    assert tr.system.coupler.weighting == "B1" and res.n_injected > 0


def test_sc3_trial_blows_up_on_a_small_box():
    """Measured limitation, kept visible: with freely moving particles SC3 is unstable. In a fully
    covered node the fluid's momentum relative to the solid is reflected every step (2ρu_s − j),
    never damped, and the force it puts on the particle feeds back through u_s; the trial fails
    its Mach health check within tens of steps (later for heavier particles). Should this start to
    pass, the operator was changed or fixed: update the page and this test."""
    from solver.trial.run import Trial
    tr = Trial(_small_scene(solid_operator="sc3"), 7)
    res = tr.run()
    assert tr.system.fluid.solid_operator == "sc3"
    assert res.provenance["solid_operator"] == "sc3"
    assert res.status == "failed" and "Mach" in res.failure_reason and res.steps < 200, (
        res.status, res.failure_reason, res.steps)


_CAMPAIGN = """name: pv
seed: 1
trials: 1
scene:
{scene}grid:
  phi: 0.2
"""


def _plan(tmp_path, scene):
    f = tmp_path / "c.yaml"
    f.write_text(_CAMPAIGN.format(scene=scene))
    return CliRunner().invoke(main, ["plan", str(f)])


@pytest.mark.parametrize("scene,field", [("  solid_operator: sc3\n", "scene.solid_operator"),
                                         ("  psm_weighting: B1\n", "scene.psm_weighting"),
                                         ("  fidelity: screening\n  solid_operator: sc3\n",
                                          "scene.solid_operator")])
def test_campaign_variant_under_a_tier_is_refused_in_one_line(tmp_path, scene, field):
    r = _plan(tmp_path, scene)
    assert r.exit_code == 2
    msg = r.output.strip()
    assert "\n" not in msg and field in msg and "fidelity: custom" in msg, msg
    assert not (tmp_path / "runs").exists()


def test_campaign_unknown_variant_is_refused_naming_the_allowed_values(tmp_path):
    r = _plan(tmp_path, "  fidelity: custom\n  resolution: 6\n  solid_operator: sc2\n")
    assert r.exit_code == 2
    msg = r.output.strip()
    assert "\n" not in msg and "scene.solid_operator" in msg and "'nebb' or 'sc3'" in msg, msg


def test_campaign_default_identity_is_unchanged():
    """The new keys at their defaults stay out of the trial identity (stored campaigns keep
    their seeds); a variant enters it."""
    from clogcampaign.expand import scene_identity
    from clogcampaign.spec import CampaignSpec
    base = {"name": "pv", "seed": 1, "trials": 1, "grid": {"phi": 0.2}}
    ident = scene_identity(CampaignSpec.model_validate(base))
    assert "psm_weighting" not in ident and "solid_operator" not in ident
    var = dict(base, scene={"fidelity": "custom", "resolution": 6, "solid_operator": "sc3"})
    assert scene_identity(CampaignSpec.model_validate(var))["solid_operator"] == "sc3"


# ------------------------------------------------------------------ drag regression
#: K/K_ZH − 1 at c = 0.125, d/δx 6, BGK τ 1 (sphere_drag, f64, steady to 1e-7 per 100 steps),
#: measured 2026-12-20 with the variants' first implementation
PINNED_D6 = {("B2", "nebb"): -0.258736, ("B1", "sc3"): 0.014402}
PIN_TOL = 1e-5


@pytest.mark.parametrize("variant", list(PINNED_D6))
def test_regression_sphere_drag_d6(variant):
    """Regression test: the Zick & Homsy error of the default (B2 + NEBB) and of B1 + SC3 at
    d/δx 6, c = 0.125, pinned to 1e-5 (a change of the default's arithmetic, or of the variants'
    plumbing, moves it)."""
    from solver.verification.sphere_array import sphere_drag
    w, o = variant
    rec = sphere_drag(0.125, 6, 1.0, "bgk", weighting=w, solid_operator=o)
    assert abs(rec.details["rel_error"] - PINNED_D6[variant]) < PIN_TOL, rec.details["rel_error"]
    assert abs(rec.details["force_balance"]) < 1e-6


# ------------------------------------------------------------------ the page's section, the CLI
def test_page_section_orders_variants_and_names_the_best():
    from analysis.psm_variants_page import section
    recs = [{"resolution": d, "weighting": w, "solid_operator": o, "c": c, "error": e * s}
            for (w, o, e) in (("B2", "nebb", -0.2), ("B2", "sc3", -0.1))
            for d, s in ((6, 1.0), (8, 0.5)) for c in (0.027, 0.125)]
    trials = [{"weighting": "B2", "solid_operator": "sc3", "status": "failed", "steps": 29,
               "n_injected": 4, "failure_reason": "fluid lattice Mach number 0.8 exceeds 0.3"}]
    text = "\n".join(section(recs, "clog bench accuracy --psm-variants", trials))
    assert "- B2 + SC3: failed after 29 steps: fluid lattice Mach" in text
    assert text.index("| B2 + SC3 | 6 |") < text.index("| B2 + NEBB (paper) | 6 |")
    assert "Smallest worst |error| over the whole table: B2 + SC3 (0.100)" in text
    assert "it falls with d/δx; the drag is too low" in text
    assert section([], "x") == []


@pytest.mark.parametrize("args,field", [(["--variants-json", "v.json"], "--variants-json"),
                                        (["--reuse-cost"], "--reuse-cost"),
                                        (["--psm-variants", "--variants-from", "v.json"], "--variants-from")])
def test_bench_accuracy_variant_options_refuse_contradictions(tmp_path, args, field):
    r = CliRunner().invoke(main, ["bench", "accuracy"] + [str(tmp_path / a) if a.endswith(".json") else a
                                                          for a in args])
    assert r.exit_code == 2 and field in r.output and "\n" not in r.output.strip(), r.output
    assert list(tmp_path.iterdir()) == []
