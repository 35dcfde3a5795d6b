"""The claims file (clogcampaign.claims): the shipped file validates, and a malformed one is refused
with one line naming the field and the allowed values, exit 2, nothing written."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from clogcampaign.claims import load_claims, parse_claims
from clogcampaign.errors import CampaignError

ROOT = Path(__file__).resolve().parents[1]

GOOD = """\
claims:
  - id: ref
    title: t
    paper: {source: "figure 9", value: "clogs"}
    campaigns: [a]
    statistic: P
    rules:
      - {at_least: 6, of: 10, at: {w_d: 1.8, phi: 0.07}}
  - id: hi
    title: t
    paper: {source: "figure 16", value: "above"}
    campaigns: [b]
    statistic: phi5
    rules:
      - {phi5_above: {claim: ref}, of: 10}
"""


def test_shipped_claims_file_validates_and_names_every_reproduction_campaign():
    claims = load_claims(ROOT / "campaigns/reproduction/claims.yaml")
    from clogcampaign.spec import load_campaign
    # the reproduction campaigns, and the reference-case study's paper-tier campaigns (claim 1's
    # scene exactly: paper tier, full scene, w/d 1.8, G 8 MPa/m, phi 0.07; with this solver's
    # and with the paper's code's sharing rule)
    files = [f for f in (ROOT / "campaigns/reproduction").rglob("*.yaml") if f.name != "claims.yaml"]
    files += [ROOT / "campaigns/reference-case" / f for f in ("paper.yaml", "paper-tclb-mapping.yaml")]
    names = {load_campaign(f)[0].name for f in files}
    assert set(claims.campaigns()) <= names
    assert {"reference", "reference-tclb", "width-no-clog", "width-clog", "width-star", "high-st", "adhesion",
            "arch-size-narrow", "arch-size-wide"} == {c.id for c in claims.claims}


def _refused(text, where, *allowed):
    """The claims text is refused in one line that names ``where`` and every ``allowed`` text."""
    with pytest.raises(CampaignError) as e:
        parse_claims(text, source="c.yaml")
    msg = e.value.one_line()
    assert where in msg and all(a in msg for a in allowed) and "\n" not in msg


@pytest.mark.parametrize("edit, where, allowed", [
    (("at_least: 6, of: 10", "most_of: 6, of: 10"), "claims[0].rules[0]", "at_least, none_of"),
    (("statistic: P", "statistic: Q"), "claims[0].statistic", "'P', 'phi5', 'phi95' or 'arch_n'"),
    (("{w_d: 1.8, phi: 0.07}", "{wd: 1.8, phi: 0.07}"), "claims[0].rules[0].at.wd", "w_d"),
    (("{claim: ref}", "{claim: nowhere}"), "claims[1].rules[0].phi5_above.claim", "allowed: ref"),
    (("of: 10, at:", "of: 10, by: 2, at:"), "claims[0].rules[0].by", "allowed: at, at_least, of"),
    (("statistic: phi5", "statistic: P"), "claims[1].statistic", "allowed with statistic P"),
    (("    title: t\n    paper: {source: \"figure 9\"", "    paper: {source: \"figure 9\""),
     "claims[0].title", "required"),
])
def test_malformed_claims_name_the_field(edit, where, allowed):
    text = GOOD.replace(*edit)
    assert text != GOOD
    _refused(text, where, allowed)


ARCH = """\
claims:
  - id: arch
    title: t
    paper: {source: "figure 14", value: "n 2 or 3"}
    campaigns: [a]
    statistic: arch_n
    rules:
      - {arch_n_in: [2, 3], share: 0.5, of: 5, at: {w_d: 1.8}}
"""


@pytest.mark.parametrize("edit, where, allowed", [
    (("statistic: arch_n", "statistic: P"), "claims[0].statistic", "allowed with statistic P"),
    (("[2, 3]", "[0, 3]"), "claims[0].rules[0].arch_n_in", "whole numbers of particles >= 1"),
    (("share: 0.5", "share: 1.5"), "claims[0].rules[0].share", "less than or equal to 1"),
    (("share: 0.5, ", ""), "claims[0].rules[0].share", "required"),
])
def test_malformed_arch_size_rule_names_the_field(edit, where, allowed):
    assert parse_claims(ARCH, source="c.yaml").rules["arch"][0].arch_n_in == [2, 3]
    text = ARCH.replace(*edit)
    assert text != ARCH
    _refused(text, where, allowed)


def test_cli_refuses_a_malformed_claims_file_in_one_line_and_writes_nothing(tmp_path):
    f = tmp_path / "claims.yaml"
    f.write_text(GOOD.replace("at_least: 6", "at_least: six"))
    doc = tmp_path / "page.md"
    r = subprocess.run([sys.executable, "-m", "analysis.reproduction", "--claims", str(f),
                        "--doc", str(doc)], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "claims[0].rules[0].at_least" in lines[0] and "integer" in lines[0]
    assert not doc.exists() and not (tmp_path / "page").exists()


POOLED = GOOD.replace("    campaigns: [a]\n", "    campaigns: [a, a2]\n    pooled: [[a, a2]]\n", 1)


@pytest.mark.parametrize("edit, where, allowed", [
    (("pooled: [[a, a2]]", "pooled: [[a, z]]"), "claims[0].pooled[0][1]", "allowed: a, a2"),
    (("pooled: [[a, a2]]", "pooled: [[a, a]]"), "claims[0].pooled[0]", "two or more different"),
    (("pooled: [[a, a2]]", "pooled: [[a, a2], [a2, a]]"), "claims[0].pooled[1][0]", "two pooled groups"),
])
def test_malformed_pooled_group_names_the_field(edit, where, allowed):
    assert parse_claims(POOLED, source="c.yaml").claims[0].pooled == [["a", "a2"]]
    text = POOLED.replace(*edit)
    assert text != POOLED
    _refused(text, where, allowed)


def test_a_trend_rule_does_not_pool():
    text = GOOD.replace("    campaigns: [b]\n", "    campaigns: [b, b2]\n    pooled: [[b, b2]]\n")
    _refused(text, "claims[1].pooled", "phi5_above", "at_least, none_of")
