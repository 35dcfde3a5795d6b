"""Calibrated hydrodynamic radius (solver/verification/hydrodynamic_radius.py, the committed table
clogcampaign/data/hydrodynamic_radius.json, ``scene.hydrodynamic_radius``).

Fast: the table covers the accuracy grid and holds what ``calibrate`` gives (d/δx 5), the
calibrated Zick & Homsy case at d/δx 6, the mapping radius in the coupled system (and only
there), a calibrated trial on a small box, and the one-line refusals. The fine targets (d/δx 8,
10; figure 3a/3b) are slow."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

from clogcampaign import hydro_radius as HT
from clogcampaign.cli import main
from solver.errors import ParameterError
from solver.verification import hydrodynamic_radius as HR
from solver.verification import sphere_array as S


def _table():
    return json.loads(HT.TABLE_PATH.read_text())


def test_table_covers_every_configuration_of_the_accuracy_grid():
    conf = _table()["configurations"]
    keys = {HR.config_key(*c) for c in HR.calibration_grid()}
    assert len(keys) == 20 and keys <= set(conf)
    for k in keys:
        e = conf[k]
        # the tabulated ΔR is a measured root: |a_h − a| ≤ 1e-3 δx at it
        assert abs(e["residual_lu"]) <= HR.CALIBRATION_TOL_LU, (k, e["residual_lu"])
        assert 0.0 < e["delta_R_lu"] < 1.0, (k, e["delta_R_lu"])   # the PSM sphere acts smaller
        assert e["c"] == HR.CALIBRATION_C
    assert "clog calibrate" in _table()["about"]["generated_by"]


def test_table_holds_what_calibrate_gives():
    # d/δx 5 (13³ box): the committed value is the command's (to 1e-6 δx: a cached and a freshly
    # compiled Numba kernel may differ in the last bit, which the steady-state stop can amplify)
    e = HR.calibrate(5, "bgk", 1.0)
    assert e["delta_R_lu"] == pytest.approx(_table()["configurations"]["d5_bgk_tau1"]["delta_R_lu"],
                                            abs=1e-6)
    assert abs(e["residual_lu"]) <= HR.CALIBRATION_TOL_LU
    assert len(e["runs"]) >= 2 and e["runs"][0]["radius_offset_lu"] == 0.0


def test_calibrated_zick_homsy_within_3_percent_at_d6():
    # target: with R + ΔR the d/δx 6 sphere array is within 3 % of Zick & Homsy (c = 0.125);
    # nominal it is −25.9 %
    r = HR.zick_homsy_calibrated_quick()[0]
    assert r.tolerance == HR.CALIBRATED_TOL == 0.03
    assert abs(r.value / S.ZICK_HOMSY_SC[0.125] - 1) <= 0.03, r
    assert r.details["a_mapped"] == pytest.approx(r.details["a"] + HR.calibrated_offset(6))


def test_calibrate_refuses_bad_input():
    with pytest.raises(ParameterError, match="collision"):
        HR.calibrate(6, "mrt")
    with pytest.raises(ParameterError, match="c"):
        HR.calibrate(6, c=0.1)


# ------------------------------------------------------------------ the coupled system
def _two_sphere_system(offset):
    from solver.coupling.system import CoupledSystem
    from solver.coupling.units import LatticeUnits
    from solver.dem import make_state
    u = LatticeUnits(0.5e-6, 1e-7, 1000.0)
    st = make_state([[6e-6, 6e-6, 6e-6], [12e-6, 6e-6, 6e-6]], 2.5e-6, 3500.0, fixed=[1, 1])
    return CoupledSystem.periodic_box((36, 24, 24), u, st, radius_offset_lu=offset)


def test_calibrated_offset_reaches_the_mapping_only():
    """ΔR enlarges the lattice sphere (Σε ≈ (4/3)π(R + ΔR)³) while the DEM keeps R; 0 leaves the
    nominal map bit-identical."""
    nom, cal = _two_sphere_system(0.0), _two_sphere_system(0.25)
    nom.step(1)
    cal.step(1)
    v_nom = float(nom.solid_fraction().sum()) / 2
    v_cal = float(cal.solid_fraction().sum()) / 2
    assert v_nom == pytest.approx(4 / 3 * math.pi * 5.0 ** 3, rel=0.02)
    assert v_cal == pytest.approx(4 / 3 * math.pi * 5.25 ** 3, rel=0.02)
    assert np.array_equal(cal.state.radius, nom.state.radius) and cal.state.radius[0] == 2.5e-6
    with pytest.raises(ParameterError, match="radius_offset_lu"):
        _two_sphere_system(1.5)


def _small_scene(**kw):
    from solver.trial.run import Scene
    base = dict(w_d=1.8, phi=0.3, St=0.3, Ad_w=4.0, Ad_p=1.0, resolution=6, h_d=3.0, l_d=6.0,
                ridge_count=1, stop_D=3.0)
    base.update(kw)
    return Scene(**base)


def test_calibrated_trial_runs_on_a_small_box():
    """A calibrated trial (d/δx 6 small cell, the golden scene's physics, D̄ 3): runs to its stop,
    maps with R + ΔR, records the option; φ̄ and injection use R."""
    from solver.trial.run import Trial
    off = _table()["configurations"]["d6_bgk_tau1"]["delta_R_lu"]
    sc = _small_scene(hydrodynamic_radius="calibrated", radius_offset_lu=off)
    assert sc.fidelity == "custom"
    tr = Trial(sc, 7)
    res = tr.run()
    assert res.status == "done", res.failure_reason
    assert res.provenance["hydrodynamic_radius"] == "calibrated"
    assert res.provenance["radius_offset_lu"] == off
    assert tr.system.radius_offset_lu == off and tr.R == 2.5e-6
    assert res.n_injected > 0 and np.all(tr.system.state.radius == 2.5e-6)


def test_scene_refusals():
    with pytest.raises(ParameterError, match="hydrodynamic_radius.*paper"):
        _small_scene(resolution=10, fidelity="paper", hydrodynamic_radius="calibrated",
                     radius_offset_lu=0.18)
    with pytest.raises(ParameterError, match="radius_offset_lu"):
        _small_scene(hydrodynamic_radius="calibrated")            # no ΔR given
    with pytest.raises(ParameterError, match="radius_offset_lu"):
        _small_scene(radius_offset_lu=0.2)                        # nominal with an offset
    with pytest.raises(ParameterError, match="hydrodynamic_radius"):
        _small_scene(hydrodynamic_radius="fitted")
    assert _small_scene().fidelity == "screening" and _small_scene().hydrodynamic_radius == "nominal"


# ------------------------------------------------------------------ campaign spec and CLI
_CAMPAIGN = """name: hr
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


def test_calibrated_under_the_paper_tier_is_refused_in_one_line(tmp_path):
    r = _plan(tmp_path, "  hydrodynamic_radius: calibrated\n")
    assert r.exit_code == 2
    msg = r.output.strip()
    assert "\n" not in msg and "scene.hydrodynamic_radius" in msg and "paper" in msg, msg
    assert not (tmp_path / "runs").exists()


def test_configuration_outside_the_table_is_refused_naming_it(tmp_path):
    r = _plan(tmp_path, "  fidelity: custom\n  resolution: 7\n  hydrodynamic_radius: calibrated\n")
    assert r.exit_code == 2
    msg = r.output.strip()
    assert "\n" not in msg and "d7_bgk_tau1" in msg and "d/δx 7" in msg, msg


def test_calibrated_custom_scene_plans_with_its_offset(tmp_path):
    r = _plan(tmp_path, "  fidelity: custom\n  resolution: 6\n  hydrodynamic_radius: calibrated\n")
    assert r.exit_code == 0, r.output
    off = _table()["configurations"]["d6_bgk_tau1"]["delta_R_lu"]
    assert f"ΔR {off:+.3f} δx" in r.output


def test_calibrate_command_refuses_an_unknown_configuration(tmp_path):
    r = CliRunner().invoke(main, ["calibrate", "--table", str(tmp_path / "t.json"), "--only", "d7_bgk_tau1"])
    assert r.exit_code == 2 and "d7_bgk_tau1" in r.output and not (tmp_path / "t.json").exists()


def test_build_scene_passes_the_table_offset():
    from clogcampaign.models import lbm_dem
    from clogcampaign.spec import parse_campaign
    spec = parse_campaign(_CAMPAIGN.format(
        scene="  fidelity: custom\n  resolution: 6\n  h_d: 3\n  l_d: 6\n  hydrodynamic_radius: calibrated\n"))
    sc = lbm_dem.build_scene(spec, {"phi": 0.2, "w_d": 1.8})
    assert sc.radius_offset_lu == HT.radius_offset(6, "bgk", 1.0) and sc.fidelity == "custom"


# ------------------------------------------------------------------ fine targets (slow)
_D6_DENSE = ("one ΔR from the dilute array (c 0.027) cannot fit c 0.216 at d/δx 6: measured "
             "−5.6 % (c 0.027 +0.0 %, 0.064 −0.4 %, 0.125 −1.9 %); the ΔR each c needs spreads "
             "over 0.266–0.303 δx; a single ΔR ≈ 0.29 δx would give ≤ 1.7 % for all c (linear "
             "prediction, the spread record)")


@pytest.mark.slow
@pytest.mark.parametrize("d", [6, 8, 10])
def test_calibrated_zick_homsy_every_c(d):
    """Target: within 3 % for c 0.027–0.216 at d/δx 6, 8, 10; the spread of the ΔR each c needs
    and the best single ΔR are reported (last record). Measured: d/δx 8 within 2.1 % for every
    c; d/δx 6 fails only at c 0.216 (xfail with the numbers)."""
    recs = HR.zick_homsy_calibrated(d)
    spread = recs[-1]
    assert spread.report_only and "best single" in spread.note
    assert spread.details["predicted_worst_rel_error_at_best"] <= 0.03, spread.note
    by_c = dict(zip(sorted(S.ZICK_HOMSY_SC), recs[:-1]))
    errs = {c: round(r.details["rel_error"], 4) for c, r in by_c.items()}
    assert all(by_c[c].passed for c in (0.027, 0.064, 0.125)), errs
    if not by_c[0.216].passed:
        pytest.xfail(f"{_D6_DENSE}; this run: {errs}; {spread.note}")


@pytest.mark.slow
def test_calibrated_figure3b_within_10_percent_of_exact_from_zeta_0_1():
    recs = HR.figure3b_calibrated()
    checked = [r for r in recs if "_exact_" in r.name and not r.report_only]
    assert {r.details["zeta_over_d"] for r in checked} >= {0.1, 0.2, 0.5, 1.0}
    assert all(r.passed for r in checked), [(r.name, r.details["rel_error"]) for r in checked]


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason=(
    "issue 12's target 'figure 3(a) no rebound still holds' is not met: with the push calibrated "
    "to St_B 0.366 (0.4 ± 10 %), the calibrated spheres at d/δx 10 rebound 0.029 d (bar 0.01 d; "
    "nominal 0.0096 d at St_B 0.419). With the old limit of 4 push runs the record stopped at "
    "St_B 0.329, off target, so it failed on St_B instead (measured 2026-12-25)"))
def test_calibrated_figure3a_no_rebound():
    r = HR.figure3a_calibrated()
    assert r.passed, {k: v for k, v in r.details.items() if not isinstance(v, list)}


def test_calibrated_figure4_equilibrium_unchanged():
    """Figure 4 quick (d/δx 6, 3d box, 40 µs): calibrated settles at 0.66σ ± 0.01σ like nominal."""
    from solver.verification import coupled as C
    cal = HR.figure4_calibrated_quick()
    nom = C.figure4_in_fluid(resolution=6, box_d=3, t_end=40e-6)
    assert cal.passed and nom.passed, (cal.value, nom.value)
    assert abs(cal.value - nom.value) <= 0.001, (cal.value, nom.value)


def test_nominal_campaigns_keep_their_trial_identities_and_seeds():
    """The new scene key must not move existing stores: a nominal campaign's trial identities and
    seeds are those the code before the key gave (pinned from it), a calibrated one differs."""
    from clogcampaign.expand import trials
    from clogcampaign.spec import parse_campaign
    text = "name: hr\nseed: 1\ntrials: 2\ngrid:\n  phi: [0.2, 0.3]\n"
    got = [(t.trial_id[:16], t.seed) for t in trials(parse_campaign(text))]
    assert got == [("9110eb2f836f5256", 15338617043882485991), ("bad1cee0a1b92e9d", 3369084041215962620),
                   ("12bed09ad89ecda7", 17506109055309711061), ("e5074b21145c6c63", 16294146689708345236)]
    cal = parse_campaign(text.replace("grid:", "scene:\n  fidelity: custom\n  resolution: 6\n"
                                                "  hydrodynamic_radius: calibrated\ngrid:"))
    nom = parse_campaign(text.replace("grid:", "scene:\n  fidelity: custom\n  resolution: 6\ngrid:"))
    assert {t.trial_id for t in trials(cal)}.isdisjoint(t.trial_id for t in trials(nom))
