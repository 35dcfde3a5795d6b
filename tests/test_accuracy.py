"""Speed against error: `solver.verification.accuracy`, `analysis.accuracy_plots` and
`clog bench accuracy`. Cheap configurations only (d/δx 4–5); no timing assertions."""
import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

from analysis import accuracy_plots as ap
from clogcampaign.cli import main
from solver.errors import ParameterError
from solver.verification import accuracy as acc
from solver.verification import coupled as C
from solver.verification import lbm as V
from solver.verification import sphere_array as S

KEYS = {"case", "resolution", "collision", "tau", "precision", "error", "seconds_per_step",
        "projected_trial_seconds", "refused"}


def test_grid_and_quick_subset():
    g = acc.grid()
    assert len(g) == 5 * 4 * 2
    assert {r for r, *_ in g} == {5, 6, 8, 10, 12}
    assert {(c, t) for _, c, t, _ in g} == {("bgk", 1.0), ("trt", 0.8), ("trt", 1.5), ("trt", 2.0)}
    q = acc.grid(quick=True)
    assert set(q) <= set(g) and len(q) == 4
    assert acc.TIERS["paper"] == (10, "bgk", 1.0, "f64")


def test_poiseuille_error_is_the_verification_value():
    # the case's error is exactly ⟨u⟩/ref − 1 of solver.verification.lbm.poiseuille at w = round(1.8·5)
    r = acc.poiseuille_error(5, "bgk", 1.0, "f64")
    v = V.poiseuille(9, 1.0, "bgk")
    assert acc.poiseuille_width(5) == 9
    assert r["error"] == pytest.approx(v.value / v.reference - 1.0, rel=1e-12, abs=1e-15)
    assert r["error_units"] == "relative" and r["tolerance"] == 0.01


def test_sphere_drag_error_is_the_verification_value_f32_close_to_f64():
    r = acc.sphere_drag_error(5, "trt", 1.5, "f64")
    v = S.sphere_drag(0.125, 5, 1.5, "trt")
    assert r["error"] == pytest.approx(v.details["rel_error"], rel=1e-12)
    # f32 populations (stored as f − w) change K by round-off only: 1e-4 relative
    r32 = acc.sphere_drag_error(5, "trt", 1.5, "f32")
    assert r32["details"]["precision"] == "f32"
    assert abs((1 + r32["error"]) / (1 + r["error"]) - 1) < 1e-4


def test_equilibrium_error_is_the_verification_value():
    r = acc.equilibrium_error(5, "bgk", 1.0, "f64")
    v = C.figure4_in_fluid(resolution=5, box_d=3, t_end=40e-6)
    assert r["error"] == pytest.approx(v.value - 0.66, abs=1e-12)
    assert r["error_units"].startswith("sigma")


def test_no_rebound_refused_above_mach_bound():
    # St_B = 0.4 fixes the approach speed physically: at d/δx 5, τ 2 it is Ma ≈ 0.18 > 0.1
    assert acc.no_rebound_approach_mach(5, 2.0) * math.sqrt(3) > 0.1
    with pytest.raises(ParameterError, match="Mach"):
        acc.no_rebound_error(5, "trt", 2.0, "f64")


def test_bad_configuration_refused():
    for args, field in [((5, "mrt", 1.0, "f64"), "collision"), ((5, "bgk", 1.0, "f16"), "precision"),
                        ((5, "bgk", 0.5, "f64"), "tau"), ((3, "bgk", 1.0, "f64"), "resolution")]:
        with pytest.raises(ParameterError) as e:
            acc.poiseuille_error(*args)
        assert e.value.field == field


def test_records_schema_refusals_recorded_not_raised():
    # d/δx 4, TRT τ 3: the reference trial's Poiseuille peak exceeds the lattice Mach bound, and so
    # does the figure-3a approach: both are recorded as refused
    recs = acc.run_accuracy(cases=["poiseuille", "no_rebound"],
                            configs=[(5, "bgk", 1.0, "f64"), (4, "trt", 3.0, "f64")], cost=True,
                            cost_steps=2, cost_rounds=2)
    assert len(recs) == 4
    for r in recs:
        assert KEYS <= set(r)
        json.dumps(r, default=float)
    bad = [r for r in recs if r["resolution"] == 4]
    assert all(r["seconds_per_step"] is None and "Mach" in r["cost_refused"] for r in bad)
    nr = next(r for r in bad if r["case"] == "no_rebound")
    assert nr["error"] is None and "Mach" in nr["refused"]
    good = next(r for r in recs if r["resolution"] == 5 and r["case"] == "poiseuille")
    assert good["refused"] is None and good["error"] is not None
    assert good["seconds_per_step"] > 0
    # projected trial = LBM steps of the reference trial × seconds per step
    steps = acc.reference_trial_steps(5, 1.0)
    assert good["projected_trial_seconds"] == pytest.approx(steps * good["seconds_per_step"])
    assert good["cost_details"]["lbm_steps_reference"] == pytest.approx(steps)
    # two round-robin cost passes, the smaller median kept
    rounds = good["cost_details"]["seconds_per_step_rounds"]
    assert len(rounds) == 2 and good["seconds_per_step"] == min(rounds)


def test_reference_trial_steps_follow_tau():
    # steps = D̄ d/(⟨v⟩ δt), δt ∝ ν* = (τ − ½)/3: τ 2 takes 3× fewer steps than τ 1
    assert acc.reference_trial_steps(10, 2.0) == pytest.approx(acc.reference_trial_steps(10, 1.0) / 3)
    # and ∝ N² at fixed τ (δt ∝ δx²)
    assert acc.reference_trial_steps(10, 1.0) == pytest.approx(4 * acc.reference_trial_steps(5, 1.0))


def test_errors_from_reuses_errors_and_runs_no_case(monkeypatch):
    old = acc.run_accuracy(cases=["poiseuille"], configs=[(5, "bgk", 1.0, "f64")], cost=False)

    def boom(*a, **k):
        raise AssertionError("a case ran although its error was reused")

    monkeypatch.setitem(acc.CASE_FUNCTIONS, "poiseuille", boom)
    new = acc.run_accuracy(cases=["poiseuille"], configs=[(5, "bgk", 1.0, "f64"), (6, "bgk", 1.0, "f64")],
                           errors_from=old, cost=False)
    assert new[0]["error"] == old[0]["error"]
    assert new[1]["error"] is None and "errors-from" in new[1]["refused"]


def test_tier_budgets_and_pareto():
    recs = []
    for (res, err, sps) in [(10, -0.12, 1.0), (8, -0.18, 0.5), (6, -0.26, 0.3), (12, -0.09, 2.0)]:
        for case, e in (("sphere_drag", err), ("poiseuille", err / 10)):
            recs.append({"case": case, "resolution": res, "collision": "bgk", "tau": 1.0,
                         "precision": "f64", "error": e, "error_units": "relative",
                         "tolerance": 0.05, "seconds_per_step": sps,
                         "projected_trial_seconds": 3600.0 * sps, "refused": None})
    b = acc.tier_budgets(recs)
    assert set(b) == {"paper", "standard", "screening"}
    assert b["paper"]["errors"] == {"sphere_drag": pytest.approx(0.12), "poiseuille": pytest.approx(0.012)}
    assert b["standard"]["projected_trial_hours"] == pytest.approx(0.5)
    assert set(b["paper"]) >= {"resolution", "collision", "tau", "precision", "errors",
                               "seconds_per_step", "projected_trial_hours"}
    # all four on the front (cost up, error down); an extra dominated point is not
    pts = [(1.0, 0.12), (0.5, 0.18), (0.3, 0.26), (2.0, 0.09), (1.5, 0.2)]
    assert ap.pareto_front(pts) == [2, 1, 0, 3]
    assert ap.dominating(recs, (10, "bgk", 1.0, "f64")) == []
    # an f32 twin of the paper tier, errors equal to round-off (1e-4): dominates only when it is
    # cheaper beyond the 10 % timing-noise margin
    for sps, expect in ((0.7, [(10, "bgk", 1.0, "f32")]), (0.95, [])):
        twin = [dict(r, precision="f32", error=r["error"] * (1 + 1e-4), seconds_per_step=sps,
                     projected_trial_seconds=3600.0 * sps) for r in recs if r["resolution"] == 10]
        assert ap.dominating(recs + twin, (10, "bgk", 1.0, "f64")) == expect
    tol = {"sphere_drag": 0.05, "poiseuille": 0.01}
    assert ap.classify_tier(b["paper"], b["paper"], tol)[0] == "fit for final maps"
    # standard: 0.18 ≤ 2 × 0.12 (and 0.018 ≤ 2 × 0.012); screening: 0.26 > 0.24
    assert ap.classify_tier(b["standard"], b["paper"], tol)[0] == "fit for production with a stated bias"
    assert ap.classify_tier(b["screening"], b["paper"], tol)[0] == "screening only"

def _fake_old(tmp_path):
    recs = acc.run_accuracy(cases=["poiseuille"], configs=[(5, "bgk", 1.0, "f64")], cost=False)
    p = tmp_path / "old.json"
    p.write_text(json.dumps(recs, default=float))
    return p, recs


def test_cli_errors_from_cost_json_doc_budget(tmp_path, monkeypatch):
    p, old = _fake_old(tmp_path)
    out = tmp_path / "a.json"
    doc = tmp_path / "page.md"
    bud = tmp_path / "budget.json"
    monkeypatch.setattr(acc, "step_cost", lambda *a, **k: {
        "seconds_per_step": 0.01, "projected_trial_seconds": 0.01 * acc.reference_trial_steps(a[0], a[2]),
        "lbm_steps_reference": acc.reference_trial_steps(a[0], a[2])})
    res = CliRunner().invoke(main, ["bench", "accuracy", "--errors-from", str(p), "--json", str(out),
                                    "--doc", str(doc), "--budget", str(bud)])
    assert res.exit_code == 0, res.output
    new = json.loads(out.read_text())
    assert new[0]["error"] == old[0]["error"] and new[0]["seconds_per_step"] == 0.01
    assert KEYS <= set(new[0])
    text = doc.read_text()
    assert "Speed against error" in text and "page.png" in text and (tmp_path / "page.png").is_file()
    assert "reused from" in text
    assert set(json.loads(bud.read_text())) == {"paper", "standard", "screening"}


@pytest.mark.parametrize("content,args", [
    (None, []),                                   # missing file
    ("not json", []),
    ('[{"case": "poiseuille"}]', []),             # records lack keys
    ('[]', []),
    (None, ["--plot", "x.txt"]),                  # bad plot suffix
])
def test_cli_bad_input_exit_2_nothing_written(tmp_path, content, args):
    src = tmp_path / "old.json"
    if content is not None:
        src.write_text(content)
    out = tmp_path / "out.json"
    extra = [a if a != "x.txt" else str(tmp_path / "x.txt") for a in args]
    res = CliRunner().invoke(main, ["bench", "accuracy", "--errors-from", str(src), "--json", str(out)]
                             + extra)
    assert res.exit_code == 2, res.output
    assert len(res.output.strip().splitlines()) == 1 and res.output.startswith("error:")
    assert not out.exists() and not (tmp_path / "x.txt").exists()


def test_no_rebound_off_target_st_b_is_a_measured_failure(monkeypatch):
    """A push calibration that ends outside St_B 0.4 ± 10 % measured another collision: the
    record says so (failed, no error) instead of reporting its gap as the no-rebound error."""
    from solver.verification import coupled
    from solver.verification.registry import Record
    off = Record("coupled_figure3a_rebound_N6", "coupled", -7e-6, 0.0, 0.01, "d", False,
                 {"St_B": 0.359, "St_B_target": 0.4, "St_B_tol_rel": 0.1,
                  "calibration": [{"St_B": 0.27}, {"St_B": 0.51}, {"St_B": 0.359, "final": True}]})
    monkeypatch.setattr(coupled, "figure3a_rebound", lambda *a, **k: off)
    rec = {"case": "no_rebound", "resolution": 6, "collision": "trt", "tau": 0.8, "precision": "f64",
           "error": None, "refused": None, "failed": None}
    acc._run_case(rec)
    assert rec["error"] is None and rec["refused"] is None
    assert "St_B 0.359 after 2 push calibration runs" in rec["failed"] and "0.4 ± 10%" in rec["failed"]


def test_regression_calibrated_radius_rebounds_at_st_b_on_target():
    """Regression test of a measured method error (issue 12): with the calibrated radius at d/δx 6
    (TRT τ 0.8, ΔR from the committed table) and the push calibrated to St_B within 0.4 ± 10 %,
    the spheres rebound ≈ 0.05 d, five times the paper tier's 0.0096 d. (With the old limit of 4
    push runs this record came from St_B 0.359 and read −7e-6 d.)"""
    from clogcampaign.hydro_radius import radius_offset
    r = acc.no_rebound_error(6, "trt", 0.8, "f64", radius_offset_lu=radius_offset(6, "trt", 0.8))
    assert abs(r["details"]["St_B"] / 0.4 - 1) <= 0.1
    assert r["error"] == pytest.approx(0.0501, abs=0.005), r["details"]["St_B"]
