"""The f32 bars (solver.verification.precision): the outcome comparison rule and a short run of
the mass-drift case's machinery (the full 5·10⁵-step record is `clog verify --only stability`)."""
import math
from types import SimpleNamespace

import numba
import pytest

from solver.verification.precision import compare_outcomes, f32_mass_drift, MASS_DRIFT_BAR


def _r(status="done", clogged=True, D=40.0):
    return SimpleNamespace(status=status, clogged=clogged, D_clog=D if clogged else math.nan)


def test_outcomes_agree_only_with_same_outcome_and_D_clog_within_one_percent():
    assert compare_outcomes(_r(D=40.0), _r(D=40.3))["agree"]            # 0.75 %
    c = compare_outcomes(_r(D=40.0), _r(D=40.5))                          # 1.25 %
    assert not c["agree"] and c["D_clog_rel_diff"] == pytest.approx(0.0125)
    assert compare_outcomes(_r(clogged=False), _r(clogged=False))["agree"]
    assert not compare_outcomes(_r(clogged=True), _r(clogged=False))["agree"]
    assert not compare_outcomes(_r(status="failed"), _r())["agree"]      # a failure is no outcome


def test_f32_mass_drift_case_reads_the_drift_over_its_horizon():
    old = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        rec = f32_mass_drift(steps=300, scene={"health_every": 100})
    finally:
        numba.set_num_threads(old)
    d = rec.details
    assert d["ran_horizon"] and d["steps"] == 300 and d["checks"] >= 3
    assert d["scene"]["precision"] == "f32" and rec.tolerance == MASS_DRIFT_BAR
    assert 0.0 <= rec.value < 1e-3 and rec.passed == (rec.value <= MASS_DRIFT_BAR)


def test_clog_verify_case_selects_by_name_and_refuses_an_unknown_one(tmp_path):
    from click.testing import CliRunner
    from clogcampaign.cli import main
    from solver.verification import cases
    assert [c.func.__name__ for c in cases(names={"f32_mass_drift", "f32_outcomes"})] == \
        ["f32_mass_drift", "f32_outcomes"]
    out = tmp_path / "v.json"
    res = CliRunner().invoke(main, ["verify", "--case", "f32_mass_drft", "--json", str(out)])
    assert res.exit_code == 2 and not out.exists()
    line = res.output.strip()
    assert "\n" not in line and "--case" in line and "f32_mass_drift" in line


def test_f64_control_runs_the_outcome_rule_on_two_f64_runs_and_is_report_only():
    """The control of the f32 outcome bar: same seed, f64 both, St changed by 1e-12 relative."""
    from solver.verification.precision import f64_perturbed_outcomes
    old = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        rec = f64_perturbed_outcomes(n_seeds=1, scene={"h_d": 3.0, "l_d": 6.0, "ridge_count": 1,
                                                       "stop_D": 1.0})
    finally:
        numba.set_num_threads(old)
    d = rec.details
    assert rec.report_only and rec.status == "report" and rec.value in (0.0, 1.0)
    assert d["rel_perturbation_St"] == 1e-12 and len(d["trials"]) == 1
    assert d["trials"][0]["status"] == ["done", "done"]
    assert rec.value == (0.0 if d["trials"][0]["agree"] else 1.0)
