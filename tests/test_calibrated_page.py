"""analysis.calibrated_page and accuracy.run_calibrated's input checks: the fast-tier bar (|error|
≤ the paper tier's on every case at ≤ 1/3 of its cost) judged from records, and a case without a
particle refused."""
import pytest
from click.testing import CliRunner

from analysis import calibrated_page as cp
from clogcampaign.cli import main
from solver.errors import ParameterError
from solver.verification import accuracy as acc

PAPER = {"errors": {"sphere_drag": 0.12, "poiseuille": 0.0031, "lubrication": 0.234},
         "projected_trial_hours": 2.4}


def _rec(case, res, err, hours=None, **kw):
    r = {"case": case, "resolution": res, "collision": "bgk", "tau": 1.0, "precision": "f64",
         "error": err, "error_units": "relative", "tolerance": 0.1}
    if hours is not None:
        r["projected_trial_seconds"] = hours * 3600.0
        r["seconds_per_step"] = 0.01
    r.update(kw)
    return r


GRID = [_rec("sphere_drag", 6, -0.26, 0.2), _rec("poiseuille", 6, 0.0083, 0.2),
        _rec("lubrication", 6, -0.5, 0.2),
        _rec("sphere_drag", 8, -0.18, 0.72), _rec("poiseuille", 8, 0.0030, 0.72),
        _rec("lubrication", 8, -0.36, 0.72),
        _rec("sphere_drag", 10, -0.12, 2.4), _rec("poiseuille", 10, 0.0031, 2.4),
        _rec("lubrication", 10, -0.234, 2.4)]


def test_bar_needs_every_case_and_the_cost():
    cal = [_rec("sphere_drag", 6, -0.02, radius_offset_lu=0.27),
           _rec("lubrication", 6, -0.1, radius_offset_lu=0.27),
           _rec("sphere_drag", 8, -0.01, radius_offset_lu=0.21),
           _rec("lubrication", 8, -0.2, radius_offset_lu=0.21)]
    rows = {r["config"][0]: r for r in cp.assess(cal, GRID, PAPER)}
    # d/δx 6: cheap, calibrated particle cases fine, but Poiseuille (no particle) keeps 0.0083
    assert rows[6]["cheap"] and rows[6]["worse"] == ["poiseuille"] and not rows[6]["qualifies"]
    assert rows[6]["errors"]["poiseuille"] == (0.0083, 0.0083)
    # d/δx 8: 0.30 of the cost, every case within the paper tier's budget
    assert rows[8]["cost_ratio"] == pytest.approx(0.3)
    assert rows[8]["worse"] == [] and rows[8]["qualifies"]
    text = "\n".join(cp.section(cal, GRID, PAPER, "clog bench accuracy --calibrated"))
    assert "Meet the bar: d/δx 8, BGK τ 1, f64 (0.30× the paper tier's cost)" in text
    assert ("poiseuille +0.0083 against 0.0031 (verification tolerance 0.1) (no particle: ΔR "
            "cannot move it)") in text


def test_a_case_worse_than_the_paper_fails_and_a_costly_candidate_fails():
    cal = [_rec("sphere_drag", 8, -0.01, radius_offset_lu=0.21),
           _rec("lubrication", 8, -0.3, radius_offset_lu=0.21),
           _rec("sphere_drag", 10, -0.0, radius_offset_lu=0.17),
           _rec("lubrication", 10, -0.1, radius_offset_lu=0.17)]
    rows = {r["config"][0]: r for r in cp.assess(cal, GRID, PAPER)}
    assert rows[8]["worse"] == ["lubrication"] and not rows[8]["qualifies"]
    assert not rows[10]["cheap"] and rows[10]["worse"] == [] and not rows[10]["qualifies"]
    text = "\n".join(cp.section(cal, GRID, PAPER, "x"))
    assert "- No candidate meets the bar." in text
    assert "its cost is 1.00×" in text


def test_no_records_no_section():
    assert cp.section([], GRID, PAPER, "x") == []


def test_run_calibrated_refuses_a_case_without_a_particle():
    with pytest.raises(ParameterError, match="poiseuille"):
        acc.run_calibrated({(6, "bgk", 1.0, "f64"): 0.27}, cases=("poiseuille",))


@pytest.mark.parametrize("args,field", [(["--calibrated-json", "c.json"], "--calibrated-json"),
                                        (["--calibrated", "--calibrated-from", "c.json"],
                                         "--calibrated-from")])
def test_bench_accuracy_calibrated_options_refuse_contradictions(tmp_path, args, field):
    r = CliRunner().invoke(main, ["bench", "accuracy"] + [str(tmp_path / a) if a.endswith(".json")
                                                          else a for a in args])
    assert r.exit_code == 2 and field in r.output and "\n" not in r.output.strip(), r.output
    assert list(tmp_path.iterdir()) == []


def test_no_rebound_line_names_the_collision_each_record_measured_and_a_failure():
    paper = {"errors": {"no_rebound": 0.0096, "sphere_drag": 0.12}, "projected_trial_hours": 2.4}
    grid = [_rec("no_rebound", 6, 0.015, 0.2, details={"St_B": 0.379, "St_B_last_step_before_contact": 0.261}),
            _rec("sphere_drag", 6, -0.26, 0.2),
            _rec("no_rebound", 8, 0.0105, 0.72, details={"St_B": 0.361, "St_B_last_step_before_contact": 0.23}),
            _rec("sphere_drag", 8, -0.18, 0.72)]
    cal = [_rec("no_rebound", 6, 0.0762, radius_offset_lu=0.27,
                details={"St_B": 0.434, "St_B_last_step_before_contact": 0.230}),
           _rec("sphere_drag", 6, -0.02, radius_offset_lu=0.27),
           _rec("no_rebound", 8, None, radius_offset_lu=0.21,
                failed="RuntimeError: St_B 0.352 after 4 push calibration runs, outside the case's 0.4 ± 10%"),
           _rec("sphere_drag", 8, 0.003, radius_offset_lu=0.21)]
    text = "\n".join(cp.section(cal, grid, paper, "x"))
    assert ("d/δx 6, BGK τ 1, f64 0.379 / 0.261 → 0.434 / 0.23; d/δx 8, BGK τ 1, f64 0.361 / 0.23 → "
            "not measured (RuntimeError: St_B 0.352") in text
    assert "no_rebound – (RuntimeError: St_B 0.352 after 4 push calibration runs" in text
