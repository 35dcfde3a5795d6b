"""``seeds:`` — what a trial's seed derives from (clogcampaign.expand.seed_key)."""
from clogcampaign.expand import trials
from clogcampaign.spec import parse_campaign

BASE = """
name: s
seed: 5
trials: 3
scene: {{fidelity: screening, stop_D: {stop}}}
grid: {{w_d: 1.8, phi: [0.1, 0.2]}}
{extra}
"""


def _trials(stop, extra=""):
    return trials(parse_campaign(BASE.format(stop=stop, extra=extra)))


def test_default_seeds_follow_the_whole_identity():
    a, b = _trials(10), _trials(20)
    assert [t.trial_id for t in a] != [t.trial_id for t in b]
    assert all(x.seed != y.seed for x, y in zip(a, b))
    assert [t.seed for t in _trials(10, "seeds: trial")] == [t.seed for t in a]


def test_point_seeds_are_shared_by_campaigns_that_differ_only_in_the_scene():
    a, b = _trials(10, "seeds: point"), _trials(20, "seeds: point")
    assert [t.trial_id for t in a] != [t.trial_id for t in b]     # different trials ...
    assert [t.seed for t in a] == [t.seed for t in b]             # ... same injection streams
    assert len({t.seed for t in a}) == len(a)                     # distinct within a campaign
    # the trial identity does not depend on the key (a store of either keeps its trial ids)
    assert [t.trial_id for t in a] == [t.trial_id for t in _trials(10)]


def test_pressure_force_ablation_pairs_with_its_baseline_and_reaches_the_scene():
    """scene.pressure_force (the G V_p force on particles): true, its default, leaves every trial
    identity as it was (a late key); false is a different trial on the same seeds (seeds:
    point) and reaches the solver's Scene; a non-boolean is refused naming the key."""
    import pytest
    from clogcampaign.errors import CampaignError
    from solver.trial.run import Scene
    base = BASE.format(stop=10, extra="seeds: point")
    on = trials(parse_campaign(base.replace("stop_D: 10", "stop_D: 10, pressure_force: true")))
    off_spec = parse_campaign(base.replace("stop_D: 10", "stop_D: 10, pressure_force: false"))
    off = trials(off_spec)
    assert [t.trial_id for t in on] == [t.trial_id for t in _trials(10, "seeds: point")]
    assert all(x.trial_id != y.trial_id and x.seed == y.seed for x, y in zip(on, off))
    assert Scene.from_campaign(off[0].point.params, off_spec.scene).pressure_force is False
    assert Scene.from_campaign(on[0].point.params, parse_campaign(base).scene).pressure_force is True
    with pytest.raises(CampaignError, match="scene.pressure_force"):
        parse_campaign(base.replace("stop_D: 10", "stop_D: 10, pressure_force: 3"))


def test_clog_trial_takes_the_campaign_trials_seed_under_point_seeds(tmp_path):
    """``clog trial --trial k`` runs trial k with the seed ``clog run`` gives it, also under
    ``seeds: point`` (it used the identity's seed there, a different injection stream)."""
    from clogcampaign.single import run_single
    text = ("name: s\nseed: 5\ntrials: 3\nseeds: point\nmodel: synthetic-logistic\n"
            "synthetic: {phi50: 0.12, width: 0.03}\ngrid: {phi: [0.1, 0.2]}\n")
    path = tmp_path / "s.yaml"
    path.write_text(text)
    planned = {(t.point.params["phi"], t.trial): t.seed for t in trials(parse_campaign(text))}
    for phi, k in ((0.1, 0), (0.2, 2)):
        _, info = run_single(path, [f"phi={phi}"], k)
        assert info["seed"] == planned[(phi, k)]


def test_tclb_mapping_is_a_late_key_paired_on_the_same_seeds_and_cpu_only():
    """scene.mapping: linear (default) leaves every identity as it was; tclb and tclb_split are
    different trials on the same seeds, reach the solver's Scene, and are refused with backend
    cuda."""
    import pytest
    from clogcampaign.errors import CampaignError
    from solver.trial.run import Scene
    base = BASE.format(stop=10, extra="seeds: point")
    lin = trials(parse_campaign(base.replace("stop_D: 10", "stop_D: 10, mapping: linear")))
    spec = parse_campaign(base.replace("stop_D: 10", "stop_D: 10, mapping: tclb"))
    tc = trials(spec)
    assert [t.trial_id for t in lin] == [t.trial_id for t in _trials(10, "seeds: point")]
    assert all(x.trial_id != y.trial_id and x.seed == y.seed for x, y in zip(lin, tc))
    assert Scene.from_campaign(tc[0].point.params, spec.scene).mapping == "tclb"
    split = parse_campaign(base.replace("stop_D: 10", "stop_D: 10, mapping: tclb_split"))
    ts = trials(split)
    assert all(x.trial_id not in (y.trial_id, z.trial_id) and x.seed == y.seed
               for x, y, z in zip(ts, lin, tc))
    assert Scene.from_campaign(ts[0].point.params, split.scene).mapping == "tclb_split"
    for m in ("tclb", "tclb_split"):
        with pytest.raises(CampaignError, match="scene.mapping"):
            parse_campaign(base.replace("stop_D: 10", f"stop_D: 10, mapping: {m}, backend: cuda"))
    with pytest.raises(CampaignError, match="scene.mapping"):
        parse_campaign(base.replace("stop_D: 10", "stop_D: 10, mapping: exact"))


def test_collected_dataset_stores_the_seed_each_trial_ran_with(tmp_path):
    """The dataset's ``seed`` is the seed clog run gives each trial, also under ``seeds: point``
    (it was the identity's seed there, which no trial ran with)."""
    import xarray as xr
    from campaign_helpers import run_clog, write_campaign
    text = ("name: s\nseed: 5\ntrials: 3\nseeds: point\nmodel: synthetic-logistic\n"
            "synthetic: {phi50: 0.12, width: 0.03}\ngrid: {phi: [0.1, 0.2]}\n")
    camp = write_campaign(tmp_path, name="s", text=text)
    run_clog("run", str(camp), "--no-progress", cwd=tmp_path, check=True)
    ds = xr.open_dataset(tmp_path / "runs" / "s" / "dataset.nc")
    for t in trials(parse_campaign(text)):
        assert int(ds["seed"].sel(phi=t.point.params["phi"], trial=t.trial)) == t.seed
