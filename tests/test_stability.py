"""Hard-case stability suite: solver/verification/stability.py.

Default run: the refusals, the single-sphere Ad_w = 70 sub-step comparison, the periodic-y and
outlet-removal contacts (coupled, small periodic boxes) and the nearly-full injection probe. The
coupled trials (stiff, fast, dense, tight, TRT τ = 0.51, prefilled injection) are ``slow``
(each 2–10 s warm on the shared 2-core machine; a cold Numba cache adds ≈ 40 s once).
"""
import math

import pytest

from solver import Scene
from solver.errors import ParameterError
from solver.verification import cases
from solver.verification import stability as S

BOUNDS = ("paper", "contact", "dlvo_wall", "dlvo_pair", "none")


def _check_nsub(rec):
    assert isinstance(rec.details["n_sub"], int) and rec.details["n_sub"] >= 1
    assert rec.details["n_sub_reason"].split(":")[0] in BOUNDS


def _check_trial(rec):
    """A coupled trial case ran its horizon bounded (and say why not when it did not)."""
    d = rec.details
    assert d["ran_horizon"], d["end_reason"]
    assert d["steps"] == d["horizon_steps"]
    assert d["end_reason"].startswith("step limit")
    assert d["checks"] > 0
    assert d["mass_drift_max"] <= 1e-6
    assert max(d["overlap_pair_max_d"], d["overlap_wall_max_d"]) < 0.05
    assert d["fluid_energy_ratio_max"] <= S.FLUID_ENERGY_GROWTH_MAX
    assert d["particle_speed_max_over_v"] <= S.PARTICLE_SPEED_MAX
    assert d["n_present_max"] > 0
    _check_nsub(rec)
    assert rec.passed


def test_all_cases_registered():
    names = {c.func.__name__ for c in cases("stability")}
    assert names >= {"adhesion_70", "adhesion_70_substep", "stokes_084", "densest", "tightest",
                     "trt_tau051", "periodic_y_contact", "outlet_contact", "injection_probe",
                     "injection_nearly_full", "mach_refusal"}


def test_mach_refusal_names_field():
    recs = S.mach_refusal()
    for r, field in zip(recs, ("St", "G", "u_target")):
        d = r.details
        assert d["refused"] and d["field"] == field and d["one_line"]
        assert d["reason"].startswith(field + ":") and "Mach" in d["reason"]
        assert r.passed
    # directly: the scene is refused before anything is built
    with pytest.raises(ParameterError) as e:
        Scene(St=2.0, resolution=10, h_d=2.0, l_d=10.0)
    assert e.value.field == "St" and "\n" not in str(e.value)


def test_adhesion70_nsub1_unstable_chosen_stable():
    r = S.adhesion_70_substep()
    d = r.details
    _check_nsub(r)
    assert d["n_sub_reason"].startswith("dlvo_wall")      # the curvature bound, not the paper rule
    assert d["n_sub"] >= 3
    assert d["stable_at_chosen"] and not d["stable_at_n_sub1"]
    assert d["at_chosen"]["energy_growth_J"] <= 1e-3 * d["at_chosen"]["depth_J"]
    assert r.passed


def test_tau05_refused():
    with pytest.raises(ParameterError) as e:
        Scene(collision="trt", tau=0.5, **S.REDUCED)
    assert e.value.field == "tau" and str(e.value).startswith("tau:") and "\n" not in str(e.value)


@pytest.mark.slow
def test_trt_tau051_runs_and_tau05_refused():
    trial, refused = S.trt_tau051()
    _check_trial(trial)
    assert trial.details["scene"]["collision"] == "trt" and trial.details["scene"]["tau"] == 0.51
    assert refused.details["field"] == "tau" and refused.details["reason"].startswith("tau:")
    assert refused.passed


def test_periodic_y_contact():
    r = S.periodic_y_contact()
    d = r.details
    _check_nsub(r)
    assert d["across_boundary"] and d["contacted"]
    assert r.value <= 1e-9                                  # same as the interior collision
    assert 0.0 < d["overlap_max_d"] < 0.05
    assert d["mass_drift"] <= 1e-6
    assert r.passed


def test_outlet_contact():
    r = S.outlet_contact()
    d = r.details
    _check_nsub(r)
    assert d["removed"] == [0]
    assert d["contact_force_before_N"] < 0.0               # the contact was live when removed
    assert d["history_slots_before"] == 1 and d["history_slots_left"] == 0
    assert r.value == 0.0
    assert d["follower_speed_max_over_v"] < 2.0
    assert r.passed


def test_injection_probe_nearly_full():
    for r in S.injection_probe():
        d = r.details
        assert d["overlap_pair_d"] <= 0.0 and d["overlap_wall_d"] <= 0.0
        assert d["attempts"] <= d["max_attempts"]
        assert d["saturated"] == ("nearly full" in d["message"])
        assert r.passed


@pytest.mark.slow
def test_adhesion70_trial():
    (r,) = S.adhesion_70()
    _check_trial(r)
    d = r.details
    assert d["n_sub_reason"].startswith("dlvo_wall")
    assert d["in_well"] and d["watch_gap_sigma_max"] < S.WELL_EDGE_SIGMA
    assert d["chosen_converged"]                           # same wall landing as 4 × n_sub
    assert d["below_bound_failed"]                         # n_sub = 1 does not
    pen = d["wall_penetration_sigma"]
    assert pen["below"] > 1.5 * pen["ref"]


@pytest.mark.slow
def test_stokes084():
    trial, refused = S.stokes_084()
    _check_trial(trial)
    assert refused.details["field"] == "St" and refused.passed


@pytest.mark.slow
def test_densest():
    r = S.densest()
    _check_trial(r)
    assert r.details["n_exits"] > 0                        # the outlet removal ran under load


@pytest.mark.slow
def test_tightest():
    _check_trial(S.tightest())


@pytest.mark.slow
def test_injection_nearly_full_trial():
    r = S.injection_nearly_full()
    _check_trial(r)
    assert r.details["prefill_phi"] > 0.3
    assert not math.isnan(r.details["injection"]["phi_after_injection_mean"])
