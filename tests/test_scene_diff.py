"""What a campaign's scene changes from the paper's (clogcampaign.spec.scene_differences): values
the paper gives read "paper", values it leaves open read "project default", and both make the
scene reduced; the verdicts' bias reads a project-default departure as of unknown direction."""
from pathlib import Path

from analysis.verdicts import scene_bias
from clogcampaign.expand import trials
from clogcampaign.spec import load_campaign, parse_campaign, scene_differences

REF = Path(__file__).resolve().parents[1] / "campaigns" / "reference-case"


def test_paper_values_and_project_defaults_are_named_apart():
    spec = parse_campaign("name: s\nseed: 1\ntrials: 1\n"
                          "scene: {fidelity: screening, h_d: 8, ridge: {length_d: 2}, pressure_force: false}\n"
                          "grid: {w_d: 1.8, phi: 0.1}\n")
    diffs = scene_differences(spec.scene)
    assert "h_d=8.0 (paper 15.0)" in diffs
    assert "ridge.length_d=2.0 (project default 1.0; not given by the paper)" in diffs
    assert "pressure_force=False (project default True; not given by the paper)" in diffs
    bias = scene_bias(diffs)
    assert bias.raises and not bias.lowers          # h_d 8 < 15 raises P
    assert len(bias.unknown) == 2                   # the two open choices: no known direction


def test_ridge_length_ablations_pair_with_the_snapped_width_screening_point():
    base, _ = load_campaign(REF / "width-screening.yaml")
    for length in ("0.5", "2"):
        spec, _ = load_campaign(REF / f"ablation-ridge-length-{length}.yaml")
        assert scene_differences(spec.scene) == [
            f"ridge.length_d={float(length)!r} (project default 1.0; not given by the paper)"]
        a = [t for t in trials(base) if t.point.params == trials(spec)[0].point.params]
        b = trials(spec)
        assert len(a) == len(b) == 4
        assert [t.seed for t in a] == [t.seed for t in b]
        assert all(x.trial_id != y.trial_id for x, y in zip(a, b))
