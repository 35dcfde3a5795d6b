"""The reproduction campaigns: the full ones are the paper's scene at the paper tier; the local ones
reduce the scene only in the direction that cannot fake their claim's verdict, within ~8 core-hours
of `clog plan`'s projected cost."""
from __future__ import annotations

from pathlib import Path

import pytest

from analysis.verdicts import scene_bias
from clogcampaign.claims import load_claims
from clogcampaign.plan import plan_table
from clogcampaign.spec import load_campaign, scene_differences

ROOT = Path(__file__).resolve().parents[1] / "campaigns" / "reproduction"
FULL = sorted(ROOT.glob("*.yaml"))
LOCAL = sorted((ROOT / "local").glob("*.yaml"))


@pytest.mark.parametrize("f", [f for f in FULL if f.name != "claims.yaml"], ids=lambda f: f.name)
def test_full_campaigns_are_the_paper_scene_at_the_paper_tier(f):
    spec, _ = load_campaign(f)
    assert spec.scene.fidelity == "paper" and scene_differences(spec.scene) == []
    info, rows = plan_table(spec)
    assert all(r.get("est_trial_s") for r in rows)


def test_local_campaigns_reduce_only_in_the_direction_their_claims_allow_and_fit_the_budget():
    claims = load_claims(ROOT / "claims.yaml")
    hours = 0.0
    for f in LOCAL:
        spec, _ = load_campaign(f)
        bias = scene_bias(scene_differences(spec.scene))
        assert bias.reduced and not bias.unknown and bias.raises != bias.lowers, f.name
        # a campaign can serve several claims (P and arch size); some of its P rules must be of the
        # direction its reduction cannot fake (a reduction that lowers P serves clogging rules, one
        # that raises P no-clogging rules; the others read "not decided by this scene", and trend
        # rules such as arch size read as provisional)
        rules = [r for cl in claims.claims if spec.name in cl.campaigns for r in claims.rules[cl.id]]
        p_rules = [r for r in rules if r.direction in ("clogging", "no_clogging")]
        assert p_rules, f.name
        want = "clogging" if bias.lowers else "no_clogging"
        assert any(r.direction == want for r in p_rules), f.name
        _, rows = plan_table(spec)
        hours += sum(r["est_trial_s"] for r in rows) * spec.trials / 3600
    assert LOCAL and hours <= 8.0
