"""Fidelity tiers: solver.fidelity, the scene's tier checks, the reduced-scene label, the
dataset's numerics/budget attributes, `clog plan` and the report/plot banners."""
from __future__ import annotations

import json

import pytest

from clogcampaign.collect import build_dataset, fidelity_attrs
from clogcampaign.errors import CampaignError
from clogcampaign.spec import FIDELITIES, SceneSpec, parse_campaign, scene_differences
from clogcampaign.store import Store
from solver.errors import ParameterError
from solver.fidelity import TIERS, relative_cost, tier_numerics, tier_of

from campaign_helpers import run_clog

BASE = "name: t\nseed: 1\ntrials: 2\ngrid:\n  w_d: 1.8\n  St: 0.3\n  phi: [0.1, 0.2]\nscene:\n"


def _spec(scene_lines: str):
    return parse_campaign(BASE + scene_lines, source="t.yaml")


def test_tier_table_is_the_issue_s():
    assert tier_numerics("paper") == {"resolution": 10, "collision": "bgk", "tau": 1.0, "precision": "f64"}
    assert tier_numerics("standard")["resolution"] == 8
    assert tier_numerics("screening")["resolution"] == 6
    for t in TIERS:
        assert tier_numerics(t)["collision"] == "bgk" and tier_numerics(t)["tau"] == 1.0
        assert tier_numerics(t)["precision"] == "f64"
    assert set(FIDELITIES) == set(TIERS) | {"custom"}
    tier_numerics("paper")["resolution"] = 99            # a copy: the table is unchanged
    assert TIERS["paper"]["resolution"] == 10
    with pytest.raises(ParameterError, match="fidelity.*allowed: paper, standard, screening"):
        tier_numerics("reduced")
    assert tier_of(8, "bgk", 1.0, "f64") == "standard" and tier_of(7, "bgk", 1.0, "f64") is None
    # (d/δx)^5 at fixed τ: nodes ∝ res³, steps ∝ res² (δt = ν* δx²/ν)
    assert relative_cost("screening") == pytest.approx(0.6 ** 5, rel=1e-12)
    assert relative_cost("standard") == pytest.approx(0.8 ** 5, rel=1e-12)


@pytest.mark.parametrize("tier", ["paper", "standard", "screening"])
def test_a_named_tier_sets_the_numerics(tier):
    s = _spec(f"  fidelity: {tier}\n").scene
    assert {k: getattr(s, k) for k in TIERS[tier]} == TIERS[tier]
    # giving a value equal to the tier's is allowed
    s2 = _spec(f"  fidelity: {tier}\n  resolution: {TIERS[tier]['resolution']}\n  tau: 1.0\n").scene
    assert s2 == s


def test_default_is_paper_tier():
    s = parse_campaign("name: t\nseed: 1\ntrials: 1\ngrid: {phi: 0.1}\n").scene
    assert s.fidelity == "paper" and (s.resolution, s.collision, s.tau, s.precision) == (10, "bgk", 1.0, "f64")


@pytest.mark.parametrize("lines,field,line", [
    ("  resolution: 6\n", "resolution", 9),                              # default tier paper
    ("  fidelity: screening\n  resolution: 8\n", "resolution", 10),
    ("  fidelity: standard\n  precision: f32\n", "precision", 10),
    ("  fidelity: paper\n  collision: trt\n  tau: 1.5\n", "collision", 10),
    ("  fidelity: screening\n  collision: trt\n", "collision", 10),
])
def test_conflicting_numerics_under_a_named_tier_are_refused(lines, field, line):
    with pytest.raises(CampaignError) as ei:
        _spec(lines)
    msg = str(ei.value)
    assert "\n" not in msg
    assert msg.startswith(f"t.yaml:{line}: scene.{field}: ") and "fidelity: custom" in msg


def test_custom_takes_the_scene_s_numerics():
    s = _spec("  fidelity: custom\n  resolution: 7\n  collision: trt\n  tau: 0.8\n  precision: f32\n").scene
    assert (s.resolution, s.collision, s.tau, s.precision) == (7, "trt", 0.8, "f32")
    with pytest.raises(CampaignError, match="scene: .*bgk is used with tau = 1 only"):
        _spec("  fidelity: custom\n  tau: 0.8\n")


def test_old_reduced_label_is_refused_with_the_allowed_values():
    with pytest.raises(CampaignError, match="scene.fidelity: must be 'paper', 'standard', 'screening' or 'custom'"):
        _spec("  fidelity: reduced\n")


def test_cli_refuses_a_tier_conflict_with_exit_2_and_writes_nothing(tmp_path):
    f = tmp_path / "c.yaml"
    f.write_text(BASE + "  fidelity: screening\n  resolution: 10\n")
    r = run_clog("run", str(f), "--store", str(tmp_path / "store"), cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    lines = [x for x in r.stderr.strip().splitlines() if x]
    assert len(lines) == 1 and "scene.resolution" in lines[0] and "fidelity: custom" in lines[0]
    assert not (tmp_path / "store").exists()


def test_scene_differences_lists_every_non_numeric_departure():
    assert scene_differences(SceneSpec()) == []
    assert scene_differences(SceneSpec(fidelity="screening")) == []      # a tier is not a scene change
    d = scene_differences(SceneSpec(fidelity="screening", h_d=4, l_d=8, stop_D=20,
                                    ridge={"count": 2}, dem={"restitution": 0.5}))
    assert d == ["h_d=4.0 (paper 15.0)", "l_d=8.0 (paper 20.0)", "ridge.count=2 (paper 5)",
                 "stop_D=20.0 (paper 200.0)", "dem.restitution=0.5 (paper 0.8)"]


def _dataset(tmp_path, scene_lines, budget=None, monkeypatch=None):
    text = BASE + scene_lines
    spec = parse_campaign(text)
    if budget is not None:
        p = tmp_path / "fidelity_budget.json"
        p.write_text(json.dumps(budget))
        monkeypatch.setattr("clogcampaign.collect.BUDGET_PATH", p)
    elif monkeypatch is not None:
        monkeypatch.setattr("clogcampaign.collect.BUDGET_PATH", tmp_path / "absent.json")
    return build_dataset(spec, text, Store(tmp_path / "store"))


BUDGET = {"screening": {"resolution": 6, "collision": "bgk", "tau": 1.0, "precision": "f64",
                        "errors": {"zick_homsy": 0.2}, "seconds_per_step": 0.5,
                        "projected_trial_hours": 3.0},
          "paper": {"resolution": 9, "collision": "bgk", "tau": 1.0, "precision": "f64",
                    "errors": {}, "seconds_per_step": 1.0, "projected_trial_hours": 9.0}}


def test_dataset_stamps_numerics_budget_and_reduced_scene(tmp_path, monkeypatch):
    ds = _dataset(tmp_path, "  fidelity: screening\n  h_d: 4\n  stop_D: 20\n", BUDGET, monkeypatch)
    a = ds.attrs
    assert a["fidelity"] == "screening" and a["numerics_resolution"] == 6
    assert (a["numerics_collision"], a["numerics_tau"], a["numerics_precision"]) == ("bgk", 1.0, "f64")
    assert json.loads(a["fidelity_budget"]) == BUDGET["screening"]
    assert a["fidelity_seconds_per_step"] == 0.5 and a["fidelity_projected_trial_hours"] == 3.0
    assert a["reduced_scene"] == "yes"
    assert a["reduced_scene_differs"] == "h_d=4.0 (paper 15.0); stop_D=20.0 (paper 200.0)"
    assert "screening fidelity" in a["title"] and "reduced scene" in a["title"]
    # the file round-trips through netCDF
    from clogcampaign.collect import write_dataset
    import xarray as xr
    write_dataset(ds, tmp_path / "d.nc")
    with xr.open_dataset(tmp_path / "d.nc") as back:
        assert back.attrs["fidelity_budget"] == a["fidelity_budget"]
        assert back.attrs["reduced_scene"] == "yes"


def test_budget_absent_mismatched_or_custom_is_not_measured(tmp_path, monkeypatch):
    a = _dataset(tmp_path, "  fidelity: standard\n", None, monkeypatch).attrs
    assert a["fidelity_budget"].startswith("not measured") and "fidelity_seconds_per_step" not in a
    assert a["reduced_scene"] == "no" and a["reduced_scene_differs"].startswith("none")
    monkeypatch.setattr("clogcampaign.collect.BUDGET_PATH", tmp_path / "b.json")
    (tmp_path / "b.json").write_text(json.dumps(BUDGET))
    spec = parse_campaign(BASE + "  fidelity: standard\n")
    assert fidelity_attrs(spec)["fidelity_budget"] == "not measured (tier standard not in the budget)"
    spec = parse_campaign(BASE + "  fidelity: paper\n")      # the budget's paper entry says d/δx 9
    assert fidelity_attrs(spec)["fidelity_budget"].startswith("not measured (the budget's paper entry")
    spec = parse_campaign(BASE + "  fidelity: custom\n  resolution: 7\n")
    assert fidelity_attrs(spec)["fidelity_budget"] == "not measured (custom numerics have no tier budget)"
    a = _dataset(tmp_path, "  fidelity: paper\n", None, monkeypatch).attrs
    assert "(" not in a["title"]                             # paper tier, full scene: no label


def test_plan_shows_tier_numerics_and_scene(tmp_path):
    f = tmp_path / "c.yaml"
    f.write_text(BASE + "  fidelity: standard\n  l_d: 8\n")
    r = run_clog("plan", str(f), cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "fidelity: standard (tier)" in r.stdout
    assert "numerics: d/δx 8, BGK τ 1, f64" in r.stdout
    assert "fidelity budget: " in r.stdout
    assert "scene: REDUCED: l_d=8.0 (paper 20.0)" in r.stdout


def test_banners_label_cheaper_tiers_and_reduced_scenes():
    from analysis.plots import provenance_tag
    assert provenance_tag({"synthetic": "no", "fidelity": "paper", "reduced_scene": "no"}) == ""
    assert provenance_tag({"synthetic": "no", "fidelity": "paper", "reduced_scene": "yes"}) == \
        "reduced scene (not the paper's)"
    assert provenance_tag({"synthetic": "no", "fidelity": "standard", "reduced_scene": "no"}) == \
        "fidelity: standard (not paper)"


def test_demo_and_campaign_files_parse_with_their_tiers():
    from pathlib import Path
    from clogcampaign.spec import load_campaign
    root = Path(__file__).resolve().parents[1] / "campaigns"
    demo, _ = load_campaign(root / "demo.yaml")
    assert demo.scene.fidelity == "screening" and demo.scene.resolution == 6
    assert scene_differences(demo.scene)                       # the demo is a reduced scene
    for f in sorted(root.glob("*.yaml")):
        load_campaign(f)


def test_solver_scene_label_follows_its_numerics():
    """solver.Scene's fidelity label is the tier its numerics are (or 'custom'); a tier name that
    contradicts the numerics is refused naming the field."""
    from solver.trial.run import Scene
    assert Scene().fidelity == "paper"
    assert Scene(resolution=6).fidelity == "screening"
    assert Scene(resolution=7).fidelity == "custom"
    assert Scene(resolution=8, fidelity="standard").fidelity == "standard"
    assert Scene(resolution=6, fidelity="custom").fidelity == "custom"
    with pytest.raises(ParameterError) as e:
        Scene(resolution=6, fidelity="paper")
    assert e.value.field == "fidelity"
    with pytest.raises(ParameterError) as e:
        Scene(fidelity="reduced")
    assert e.value.field == "fidelity"
