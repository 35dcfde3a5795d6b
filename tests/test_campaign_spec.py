"""Campaign spec: validation gives a one-line error naming the YAML path, exit 2, nothing written."""
from __future__ import annotations

import pytest
from click.testing import CliRunner

from clogcampaign.cli import main
from clogcampaign.errors import CampaignError
from clogcampaign.spec import grid_values, parse_campaign

BASE = """\
name: bad
seed: 1
trials: 2
model: synthetic-logistic
synthetic: {phi50: 0.1, width: 0.02}
"""
GRID = "grid:\n  phi: [0.05, 0.1]\n"


def case(extra_top="", grid=GRID, base=BASE):
    return base + extra_top + grid


MALFORMED = [
    # (id, yaml text, substring the one-line error must contain)
    ("phi-too-big", case(grid="grid:\n  phi: 0.5\n"), "grid.phi"),
    ("phi-zero", case(grid="grid:\n  phi: [0.0, 0.1]\n"), "grid.phi"),
    ("phi-missing", case(grid="grid:\n  w_d: 1.8\n"), "grid"),
    ("w_d-one", case(grid=GRID + "  w_d: 1.0\n"), "grid.w_d"),
    ("St-zero", case(grid=GRID + "  St: 0\n"), "grid.St"),
    ("St-negative", case(grid=GRID + "  St: [-1, 0.1]\n"), "grid.St"),
    ("mu-negative", case(grid=GRID + "  mu: -0.1\n"), "grid.mu"),
    ("Ad_w-negative", case(grid=GRID + "  Ad_w: -1\n"), "grid.Ad_w"),
    ("unknown-axis", case(grid=GRID + "  foo: 1\n"), "grid.foo"),
    ("unknown-top-key", case(extra_top="colour: red\n"), "colour"),
    ("unknown-scene-key", case(extra_top="scene: {resolutio: 10}\n"), "scene.resolutio"),
    ("resolution-small", case(extra_top="scene: {resolution: 3}\n"), "scene.resolution"),
    ("resolution-type", case(extra_top="scene: {resolution: ten}\n"), "scene.resolution"),
    ("tau-half", case(extra_top="scene: {tau: 0.5, collision: trt}\n"), "scene.tau"),
    ("collision-unknown", case(extra_top="scene: {collision: lbm}\n"), "scene.collision"),
    ("precision-unknown", case(extra_top="scene: {precision: f16}\n"), "scene.precision"),
    ("bgk-tau", case(extra_top="scene: {tau: 0.8}\n"), "scene"),
    ("ridge-unknown-key", case(extra_top="scene: {ridge: {heigth_d: 0.1}}\n"), "scene.ridge.heigth_d"),
    ("ridge-height", case(extra_top="scene: {ridge: {height_d: 0.6}}\n"), "scene.ridge.height_d"),
    ("poisson", case(extra_top="scene: {dem: {poisson: 0.7}}\n"), "scene.dem.poisson"),
    ("restitution", case(extra_top="scene: {dem: {restitution: 1.5}}\n"), "scene.dem.restitution"),
    ("stop-negative", case(extra_top="scene: {stop_D: -5}\n"), "scene.stop_D"),
    ("duplicate-axis", case(grid="grid:\n  phi: 0.1\n  phi: 0.2\n"), "grid.phi: duplicate"),
    ("duplicate-top", case(extra_top="seed: 2\n"), "seed: duplicate"),
    ("python-tag", case(extra_top="description: !!python/object/apply:os.system ['true']\n"), "description"),
    ("name-traversal", case(base=BASE.replace("name: bad", "name: ../evil")), "name"),
    ("name-dots", case(base=BASE.replace("name: bad", "name: a..b")), "name"),
    ("name-slash", case(base=BASE.replace("name: bad", "name: a/b")), "name"),
    ("seed-negative", case(base=BASE.replace("seed: 1", "seed: -1")), "seed"),
    ("seed-string", case(base=BASE.replace("seed: 1", "seed: x")), "seed"),
    ("trials-zero", case(base=BASE.replace("trials: 2", "trials: 0")), "trials"),
    ("trials-bool", case(base=BASE.replace("trials: 2", "trials: true")), "trials"),
    ("trials-string", case(base=BASE.replace("trials: 2", 'trials: "4"')), "trials: must be an integer"),
    ("model-unknown", case(base=BASE.replace("model: synthetic-logistic", "model: cfd")), "model"),
    ("zip-unequal", case(grid=GRID + "  w_d: [1.8, 2.4]\n  St: [0.1, 0.2, 0.3]\nzip: [[w_d, St]]\n"), "zip[0]"),
    ("zip-unknown-axis", case(grid=GRID + "  w_d: [1.8, 2.4]\nzip: [[w_d, St]]\n"), "zip[0]"),
    ("zip-phi", case(grid="grid:\n  phi: [0.05, 0.1]\n  w_d: [1.8, 2.4]\nzip: [[w_d, phi]]\n"), "zip[0]"),
    ("zip-twice", case(grid=GRID + "  w_d: [1.8, 2.4]\n  St: [0.1, 0.2]\n  mu: [0.2, 1]\n"
                       "zip: [[w_d, St], [St, mu]]\n"), "zip[1]"),
    ("St-and-G", case(grid=GRID + "  St: 0.1\n  G: 1000\n"), "grid.G"),
    ("Ad_w-and-A132", case(grid=GRID + "  Ad_w: 4\n  A132: 2e-21\n"), "grid.A132"),
    ("range-direction", case(grid="grid:\n  phi: {start: 0.1, stop: 0.01, step: 0.01}\n"),
     "grid.phi: range start 0.1 is above stop 0.01"),
    ("range-incomplete", case(grid="grid:\n  phi: {start: 0.1, stop: 0.2}\n"),
     "grid.phi: a range needs step or num"),
    ("range-extra-key", case(grid="grid:\n  phi: {start: 0.1, stop: 0.2, num: 3, step: 1}\n"),
     "grid.phi: give step or num, not both"),
    ("range-step-zero", case(grid="grid:\n  phi: {start: 0.1, stop: 0.2, step: 0}\n"),
     "grid.phi: range step must be > 0, got 0"),
    ("range-step-negative", case(grid="grid:\n  phi: {start: 0.1, stop: 0.2, step: -0.05}\n"),
     "grid.phi: range step must be > 0, got -0.05"),
    ("range-num-above", case(grid="grid:\n  phi: {start: 0.3, stop: 0.2, num: 3}\n"),
     "grid.phi: range start 0.3 is above stop 0.2"),
    ("range-num-fraction", case(grid="grid:\n  phi: {start: 0.1, stop: 0.2, num: 2.5}\n"),
     "grid.phi: range num must be an integer"),
    ("range-unknown-key", case(grid="grid:\n  phi: {start: 0.1, stop: 0.2, stp: 0.05}\n"),
     "grid.phi: unknown range key 'stp'"),
    ("range-no-start", case(grid="grid:\n  phi: {stop: 0.2, num: 3}\n"), "grid.phi: a range needs start and stop"),
    ("synthetic-missing", case(base=BASE.replace("synthetic: {phi50: 0.1, width: 0.02}\n", "")), "synthetic"),
    ("synthetic-width", case(base=BASE.replace("width: 0.02", "width: 0")), "synthetic.width: width must be > 0"),
    ("synthetic-with-lbm", case(base=BASE.replace("model: synthetic-logistic", "model: lbm-dem")), "synthetic"),
    ("yaml-syntax", case(grid="grid: [\n"), "invalid YAML"),
    ("not-a-mapping", "- 1\n- 2\n", "mapping"),
    ("empty", "", "empty"),
    ("phi-string", case(grid="grid:\n  phi: '0.1'\n"), "grid.phi"),
    ("phi-repeated", case(grid="grid:\n  phi: [0.1, 0.1]\n"), "grid.phi"),
    ("merge-key", case(extra_top="description: &a {resolution: 8}\nscene:\n  <<: *a\n"), "merge keys"),
]


@pytest.mark.parametrize("name,text,needle", MALFORMED, ids=[m[0] for m in MALFORMED])
def test_malformed_campaign_one_line_exit_2_nothing_written(tmp_path, monkeypatch, name, text, needle):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "c.yaml").write_text(text)
    result = CliRunner().invoke(main, ["run", "c.yaml", "--no-progress"])
    assert result.exit_code == 2, (result.output, result.exception)
    err = result.stderr.strip()
    assert len(err.splitlines()) == 1, err
    assert err.startswith("error: ") and needle in err, err
    assert "Value error" not in err, err       # pydantic's wording never reaches the user
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.yaml"], "something was written"


def test_malformed_count_at_least_30():
    assert len(MALFORMED) >= 30


def test_error_names_line_number():
    text = case(grid="grid:\n  phi: [0.05, 0.1]\n  w_d: 0.5\n")
    with pytest.raises(CampaignError) as exc:
        parse_campaign(text, source="c.yaml")
    assert exc.value.line == 8 and "c.yaml:8:" in str(exc.value)


def test_python_tag_is_never_executed(tmp_path):
    marker = tmp_path / "pwned"
    text = case(extra_top=f"description: !!python/object/apply:os.system ['touch {marker}']\n")
    with pytest.raises(CampaignError):
        parse_campaign(text)
    assert not marker.exists()


def test_scene_defaults_are_the_paper_scene():
    spec = parse_campaign(case())
    s = spec.scene
    assert (s.resolution, s.h_d, s.l_d, s.density_ratio, s.tau, s.collision) == (10, 15, 20, 3.5, 1.0, "bgk")
    assert (s.ridge.height_d, s.ridge.count, s.ridge.length_d) == (0.1, 5, 1.0)
    assert (s.dlvo.kappa, s.dlvo.permittivity, s.dlvo.psi, s.dlvo.sigma) == (0.231e9, 0.708e-9, 0.025, 0.5e-9)
    assert (s.dem.youngs_modulus, s.dem.poisson, s.dem.restitution) == (5e6, 0.5, 0.8)
    assert (s.d, s.rho_f, s.nu, s.stop_D) == (5e-6, 1000.0, 1e-6, 200.0)


@pytest.mark.parametrize("spec_text,expected", [
    ("{start: 0.02, stop: 0.1, step: 0.02}", [0.02, 0.04, 0.06, 0.08, 0.1]),   # stop on the grid
    ("{start: 0.02, stop: 0.09, step: 0.02}", [0.02, 0.04, 0.06, 0.08]),       # stop off the grid
    ("{start: 0.1, stop: 0.3, num: 3}", [0.1, 0.2, 0.3]),
    ("0.05", [0.05]),
    ("[0.3, 0.1]", [0.3, 0.1]),
])
def test_axis_forms(spec_text, expected):
    spec = parse_campaign(case(grid=f"grid:\n  phi: {spec_text}\n"))
    assert grid_values(spec)["phi"] == pytest.approx(expected, abs=1e-12)


def test_plain_exponent_floats_are_numbers():
    spec = parse_campaign(case(grid="grid:\n  phi: [0.05, 0.1]\n  G: 8.0e6\n  A132: 2e-21\n"))
    assert grid_values(spec)["G"] == [8.0e6] and grid_values(spec)["A132"] == [2e-21]
    # a quoted value stays a string and is refused
    with pytest.raises(CampaignError):
        parse_campaign(case(grid="grid:\n  phi: [0.05, 0.1]\n  G: '8.0e6'\n"))


LBM_BASE = """\
name: defaults
seed: 1
trials: 1
model: lbm-dem
grid:
  phi: 0.1
"""


def test_campaign_defaults_build_exactly_the_solver_default_scene():
    """One source of defaults: a campaign that gives nothing but φ̄ builds solver.Scene()
    (every field, the DLVO constants and the contact material included)."""
    from solver import Scene
    from clogcampaign.expand import points
    from clogcampaign.models.lbm_dem import build_scene
    spec = parse_campaign(LBM_BASE)
    (pt,) = points(spec)
    built = build_scene(spec, pt.params)
    assert built == Scene()
    assert built.as_dict() == Scene().as_dict()


@pytest.mark.parametrize("block,value,field", [
    ("dlvo", "{psi: -0.01}", "psi"), ("dlvo", "{inner_ramp: 0}", "inner_ramp"),
    ("dlvo", "{sigma: 2.0e-7}", "inner_ramp"), ("dlvo", "{kappa: 0}", "kappa"),
    ("dem", "{youngs_modulus: 0}", "youngs_modulus"), ("dem", "{poisson: -1}", "poisson")])
def test_scene_blocks_are_refused_by_the_solvers_own_checks(block, value, field):
    """The dlvo and dem blocks are checked by solver.dlvo.DLVOConstants and
    solver.dem.materials.Material themselves, so a campaign refuses exactly what a trial would."""
    with pytest.raises(CampaignError) as exc:
        parse_campaign(case(extra_top=f"scene: {{{block}: {value}}}\n"))
    assert f"scene.{block}.{field}: " in str(exc.value), str(exc.value)


def test_zero_surface_potential_is_allowed_by_campaign_and_solver():
    """ψ = 0 (no double-layer repulsion) is one value both accept: the solver's check is ψ ≥ 0."""
    spec = parse_campaign(case(extra_top="scene: {dlvo: {psi: 0}}\n"))
    assert spec.scene.dlvo.psi == 0.0


def test_n_sub_min_reaches_the_scene_and_the_identity_only_off_its_default():
    """scene.n_sub_min (a floor on n_sub, an ablation) builds the Scene's field and its n_sub; at
    its default 1 it stays out of the trial identity and of the scene's checkpoint name, so stored
    campaigns and checkpoints keep theirs; it is numerics, not a reduced scene; 0 is refused
    naming the field."""
    from clogcampaign.expand import points, scene_identity, trials
    from clogcampaign.models.lbm_dem import build_scene
    from clogcampaign.spec import scene_differences
    base = parse_campaign(LBM_BASE)
    floor = parse_campaign(LBM_BASE.replace("model: lbm-dem\n", "model: lbm-dem\nscene: {n_sub_min: 8}\n"))
    assert "n_sub_min" not in scene_identity(base) and scene_identity(floor)["n_sub_min"] == 8
    (pt,) = points(floor)
    sc = build_scene(floor, pt.params)
    assert sc.n_sub_min == 8 and sc.derived["n_sub"] == 8 and "n_sub_min" in sc.identity()
    plain = build_scene(base, points(base)[0].params)
    assert plain.n_sub_min == 1 and "n_sub_min" not in plain.identity()
    assert [t.trial_id for t in trials(base)] != [t.trial_id for t in trials(floor)]
    assert scene_differences(floor.scene) == scene_differences(base.scene)
    with pytest.raises(CampaignError, match="scene.n_sub_min"):
        parse_campaign(LBM_BASE.replace("model: lbm-dem\n", "model: lbm-dem\nscene: {n_sub_min: 0}\n"))


def test_clog_window_reaches_the_scene_and_the_identity_only_off_its_default():
    """scene.clog_window_d (the clog criterion's window, d/⟨v⟩) builds the Scene's field; at its
    default 20 it stays out of the trial identity (stored campaigns keep their identities and
    seeds), set to 120 it enters it; 0 is refused naming the field."""
    from clogcampaign.expand import points, scene_identity, trials
    from clogcampaign.models.lbm_dem import build_scene
    base = parse_campaign(LBM_BASE)
    longer = parse_campaign(LBM_BASE.replace("model: lbm-dem\n",
                                             "model: lbm-dem\nscene: {clog_window_d: 120}\n"))
    assert "clog_window_d" not in scene_identity(base)
    assert scene_identity(longer)["clog_window_d"] == 120.0
    (pt,) = points(longer)
    assert build_scene(longer, pt.params).clog_window_d == 120.0
    assert build_scene(base, points(base)[0].params).clog_window_d == 20.0
    a, b = trials(base), trials(longer)
    assert [t.trial_id for t in a] != [t.trial_id for t in b]
    with pytest.raises(CampaignError, match="scene.clog_window_d"):
        parse_campaign(LBM_BASE.replace("model: lbm-dem\n", "model: lbm-dem\nscene: {clog_window_d: 0}\n"))
