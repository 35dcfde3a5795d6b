"""The reproduction machinery (analysis.verdicts, analysis.reproduction) on small synthetic
datasets: each verdict kind, a claim with missing data, the reduced-scene direction rule, and the
generated page with its figures."""
from __future__ import annotations

import numpy as np
import pytest

from analysis import reproduction, verdicts as V
from clogcampaign.claims import parse_claims
from tests.analysis_data import make_dataset

HEAD = "claims:\n"
CLAIM = """\
  - id: {id}
    title: "{id}"
    paper: {{source: "figure 1", value: "v"}}
    campaigns: [{campaigns}]
    statistic: {stat}
    rules:
{rules}
"""


def claims(*items):
    text = HEAD + "".join(CLAIM.format(id=i, campaigns=c, stat=s,
                                       rules="".join(f"      - {r}\n" for r in rules))
                          for i, c, s, rules in items)
    return parse_claims(text, source="test.yaml")


def counts_ds(name, per_point, trials, *, w=(1.8,), phi=(0.07,), differs="none (the paper's scene)",
              fidelity="paper"):
    """A dataset whose (w/d, φ̄) cell holds exactly the given (clogged, done) counts; the other
    trials pending."""
    ds, _ = make_dataset(phis=np.array(phi, float), trials=trials, axes={"w_d": list(w)}, seed=1)
    clog = np.zeros(ds["clogged"].shape, bool)
    status = np.full(ds["status"].shape, "pending", dtype=object)
    for (wi, pi), (c, d) in per_point.items():
        status[wi, pi, :d] = "done"
        clog[wi, pi, :c] = True
    ds["clogged"].values[...] = clog
    ds["status"] = (ds["status"].dims, status.astype(str))
    ds.attrs.update(campaign_name=name, reduced_scene_differs=differs, fidelity=fidelity,
                    reduced_scene="no" if differs.startswith("none") else "yes")
    return ds


AT_LEAST = "{at_least: 6, of: 10, at: {w_d: 1.8, phi: 0.07}}"


@pytest.mark.parametrize("c, d, verdict", [
    (6, 10, V.REPRODUCED), (5, 10, V.NOT_REPRODUCED), (3, 4, V.NOT_ENOUGH),
    (6, 7, V.REPRODUCED),          # decided before the last trials: 6 clogs already
    (0, 5, V.NOT_REPRODUCED),      # 0 of 5 done: even 5 more clogs give 5 < 6
])
def test_at_least_gives_each_verdict(c, d, verdict):
    cl = claims(("ref", "a", "P", [AT_LEAST]))
    rows = V.evaluate(cl, {"a": counts_ds("a", {(0, 0): (c, d)}, 10)})
    assert [r.verdict for r in rows] == [verdict]
    assert rows[0].n == d and f"{c}/{d}" in rows[0].ours and "[" in rows[0].ours


def test_two_rules_on_one_point_count_its_trials_once():
    cl = claims(("p", "a", "P", [AT_LEAST, "{P_at_least: 0.5, of: 10, at: {w_d: 1.8, phi: 0.07}}"]))
    row = V.evaluate(cl, {"a": counts_ds("a", {(0, 0): (2, 3)}, 10)})[0]
    assert row.n == 3 and row.ours.count("2/3") == 1, row


def test_claim_without_data_says_so_and_other_claims_still_judged():
    cl = claims(("ref", "a", "P", [AT_LEAST]), ("adh", "b, c", "P", [AT_LEAST]))
    rows = V.evaluate(cl, {"a": counts_ds("a", {(0, 0): (7, 10)}, 10)})
    assert [(r.claim, r.verdict) for r in rows] == [("ref", V.REPRODUCED), ("adh", V.NO_DATA)]
    assert "no dataset of b, c" in rows[1].ours


def test_a_point_missing_from_the_campaign_is_not_enough_trials():
    cl = claims(("ref", "a", "P", ["{at_least: 6, of: 10, at: {w_d: 1.8, phi: 0.2}}"]))
    rows = V.evaluate(cl, {"a": counts_ds("a", {(0, 0): (7, 10)}, 10)})
    assert rows[0].verdict == V.NOT_ENOUGH and "not in this campaign" in rows[0].ours


@pytest.mark.parametrize("c, d, verdict", [(0, 20, V.REPRODUCED), (1, 20, V.NOT_REPRODUCED),
                                           (0, 12, V.NOT_ENOUGH), (1, 3, V.NOT_REPRODUCED)])
def test_none_of(c, d, verdict):
    cl = claims(("nc", "a", "P", ["{none_of: 20, at: {w_d: 2.2, phi: 0.36}}"]))
    ds = counts_ds("a", {(0, 0): (c, d)}, 20, w=(2.2,), phi=(0.36,))
    assert V.evaluate(cl, {"a": ds})[0].verdict == verdict


@pytest.mark.parametrize("rule, c, verdict", [
    ("{P_at_least: 0.95, of: 20, at: {phi: 0.01}}", 18, V.REPRODUCED),   # Wilson upper 0.97
    ("{P_at_least: 0.95, of: 20, at: {phi: 0.01}}", 17, V.NOT_REPRODUCED),  # Wilson upper 0.948
    ("{P_below: 0.95, of: 20, at: {phi: 0.01}}", 18, V.REPRODUCED),
    ("{P_below: 0.95, of: 20, at: {phi: 0.01}}", 19, V.NOT_REPRODUCED),
])
def test_probability_rules(rule, c, verdict):
    cl = claims(("p", "a", "P", [rule]))
    ds = counts_ds("a", {(0, 0): (c, 20)}, 20, phi=(0.01,))
    assert V.evaluate(cl, {"a": ds})[0].verdict == verdict


NO_CLOG = "{none_of: 20, at: {w_d: 2.2, phi: 0.36}}"
CLOG = "{at_least: 1, of: 20, at: {w_d: 2.2, phi: 0.36}}"
SMALL = "h_d=8.0 (paper 15.0); l_d=12.0 (paper 20.0)"
SHORT = "stop_D=50.0 (paper 200.0)"


@pytest.mark.parametrize("rule, differs, c, verdict", [
    (NO_CLOG, SMALL, 0, V.REPRODUCED),        # a smaller cell raises P: "no clog" stands
    (NO_CLOG, SMALL, 2, V.NOT_DECIDED),       # ... but its clogs could be the reduction's
    (NO_CLOG, SHORT, 0, V.NOT_DECIDED),       # a shorter D̄ lowers P: "no clog" could be faked
    (NO_CLOG, SHORT, 2, V.NOT_REPRODUCED),    # ... clogs despite it refute
    (CLOG, SHORT, 2, V.REPRODUCED),           # clogs despite a shorter D̄ stand
    (CLOG, SHORT, 0, V.NOT_DECIDED),
    (CLOG, SMALL, 2, V.NOT_DECIDED),
    (CLOG, SMALL, 0, V.NOT_REPRODUCED),
    (CLOG, SMALL + "; " + SHORT, 2, V.NOT_DECIDED),          # both directions: nothing decided
    (NO_CLOG, "dlvo.psi=-0.01 (paper -0.03)", 0, V.NOT_DECIDED),   # unknown direction
])
def test_reduced_scene_decides_only_in_the_direction_it_cannot_fake(rule, differs, c, verdict):
    cl = claims(("w", "a", "P", [rule]))
    ds = counts_ds("a", {(0, 0): (c, 20)}, 20, w=(2.2,), phi=(0.36,), differs=differs)
    row = V.evaluate(cl, {"a": ds})[0]
    assert row.verdict == verdict and row.reduced and row.scene == differs


def _widths(clogs):
    w = (2.2, 2.4, 2.6, 2.7)
    return counts_ds("w", {(i, 0): (c, 20) for i, c in enumerate(clogs)}, 20, w=w, phi=(0.36,))


@pytest.mark.parametrize("clogs, verdict", [((0, 3, 2, 0), V.REPRODUCED),
                                            ((0, 3, 2, 1), V.NOT_REPRODUCED),
                                            ((0, 3, 0, 0), V.NOT_REPRODUCED)])
def test_w_star(clogs, verdict):
    cl = claims(("ws", "w", "P", ["{w_star: 2.6, of: 20, at: {phi: 0.36}}"]))
    row = V.evaluate(cl, {"w": _widths(clogs)})[0]
    assert row.verdict == verdict and "widest clogging w/d" in row.ours


def _sweep(name, phi50, trials=10):
    phis = np.round(np.arange(0.02, 0.37, 0.04), 2)
    ds, _ = make_dataset(phis=phis, trials=trials, phi50=phi50, width=0.03, axes={"w_d": [1.8]},
                         seed=int(phi50 * 1000))
    ds.attrs.update(campaign_name=name, reduced_scene_differs="none (the paper's scene)",
                    fidelity="paper")
    ds["derived_St"] = (("w_d", "phi"), np.full((1, phis.size), 0.105))
    return ds


TREND = [("ref", "r", "P", ["{at_least: 1, of: 10, at: {w_d: 1.8, phi: 0.1}}"]),
         ("hi", "h", "phi5", ["{phi5_above: {claim: ref, beyond_ci: true}, of: 10, at: {w_d: 1.8}}"])]


def test_phi5_above_reproduced_when_beyond_both_cis_and_not_when_equal():
    cl = claims(*TREND)
    far = V.evaluate(cl, {"r": _sweep("r", 0.12), "h": _sweep("h", 0.30)}, n_boot=200)
    assert far[1].verdict == V.REPRODUCED and "φ̄5" in far[1].ours
    same = V.evaluate(cl, {"r": _sweep("r", 0.20), "h": _sweep("h", 0.201)}, n_boot=200)
    assert same[1].verdict == V.NOT_REPRODUCED
    alone = V.evaluate(cl, {"h": _sweep("h", 0.30)}, n_boot=200)
    assert [r.verdict for r in alone] == [V.NO_DATA, V.NOT_ENOUGH]


def test_trend_in_a_reduced_scene_is_provisional():
    cl = claims(*TREND)
    h = _sweep("h", 0.30)
    h.attrs["reduced_scene_differs"] = SHORT
    row = V.evaluate(cl, {"r": _sweep("r", 0.12), "h": h}, n_boot=200)[1]
    assert row.verdict == V.REPRODUCED + " (provisional: reduced scene)"


def test_page_from_stores(tmp_path):
    cfile = tmp_path / "claims.yaml"
    cfile.write_text(HEAD + "".join(CLAIM.format(id=i, campaigns=c, stat=s,
                                                 rules="".join(f"      - {r}\n" for r in rules))
                                    for i, c, s, rules in [
        ("reference", "r, r-local", "P", ["{at_least: 1, of: 10, at: {w_d: 1.8, phi: 0.1}}"]),
        ("width-clog", "w", "P", ["{at_least: 1, of: 20, at: {w_d: 2.4, phi: 0.36}}"]),
        ("high-st", "h", "phi5", ["{phi5_above: {claim: reference}, of: 10, at: {w_d: 1.8}}"]),
        ("adhesion", "a", "P", ["{at_least: 18, of: 20, at: {w_d: 1.8, phi: 0.01}}"])]))
    stores = []
    local = _sweep("r-local", 0.12)
    local.attrs.update(reduced_scene_differs=SHORT, fidelity="screening")
    for ds in (_sweep("r", 0.12), local, _widths((0, 3, 2, 0))):
        d = tmp_path / ds.attrs["campaign_name"]
        d.mkdir()
        ds.to_netcdf(d / "dataset.nc")
        stores.append(str(d))
    stores.append(str(tmp_path / "never-collected"))
    (tmp_path / "local").mkdir()
    (tmp_path / "local" / "r.yaml").write_text(
        "name: r-local\nseed: 1\ntrials: 2\nscene: {fidelity: screening, stop_D: 50}\n"
        "grid: {w_d: 1.8, G: 8.0e6, phi: 0.07}\n")
    doc = tmp_path / "docs" / "reproduction.md"
    doc.parent.mkdir()
    assert reproduction.main(stores + ["--claims", str(cfile), "--doc", str(doc),
                                       "--local", str(tmp_path / "local"), "--n-boot", "200"]) == 0
    page = doc.read_text()
    assert "python -m analysis.reproduction" in page and "Do not edit by hand" in page
    rows = [l for l in page.splitlines() if l.startswith("| **")]
    assert len(rows) == 5      # reference × 2 campaigns, width, high-st (no data), adhesion (no data)
    assert sum("no data" in r for r in rows) == 2
    assert any("r-local" in r and "**reduced**: stop_D=50.0" in r and "screening" in r for r in rows)
    assert "never-collected" in page
    assert (doc.parent / "reproduction" / "p-phi-reference.png").is_file()
    assert (doc.parent / "reproduction" / "p-width.png").is_file()
    assert (doc.parent / "reproduction" / "phi5-st.png").is_file()   # the reference sweep's φ̄5
    assert "What the reduced local run can decide" in page
    sweep = [l for l in page.splitlines() if l.startswith("| r (paper) | w_d 1.8")]
    assert len(sweep) == 1 and "[" in sweep[0]     # the reference sweep's φ̄5/φ̄95 with CIs
    local_rows = [l for l in page.splitlines() if l.startswith("| reference | r-local")]
    assert local_rows and "at_least at w_d 1.8, phi 0.1: a pass" in local_rows[0].split("|")[8]
    assert "a failure" in local_rows[0].split("|")[9]
    assert "1.8 → 1.833, a/d 0.167" in local_rows[0].split("|")[4]


def test_trend_against_a_reduced_reference_is_provisional_and_full_reference_preferred():
    cl = claims(("ref", "r, r-local", "P", ["{at_least: 1, of: 10, at: {w_d: 1.8, phi: 0.1}}"]),
                TREND[1])
    red = _sweep("r-local", 0.12)
    red.attrs["reduced_scene_differs"] = SHORT
    only_reduced = V.evaluate(cl, {"r-local": red, "h": _sweep("h", 0.30)}, n_boot=200)
    assert only_reduced[-1].verdict == V.REPRODUCED + " (provisional: reduced scene)"
    both = V.evaluate(cl, {"r-local": red, "r": _sweep("r", 0.12), "h": _sweep("h", 0.30)},
                      n_boot=200)
    assert both[-1].verdict == V.REPRODUCED


def test_page_reads_a_store_collected_by_clog(tmp_path):
    """A real store (synthetic-logistic campaign run and collected by the CLI) is judged by name."""
    from tests.campaign_helpers import run_clog
    f = tmp_path / "c.yaml"
    f.write_text("name: ref-store\nseed: 5\ntrials: 6\nmodel: synthetic-logistic\n"
                 "synthetic: {phi50: 0.05, width: 0.01}\ngrid:\n  w_d: 1.8\n  phi: [0.07, 0.14]\n")
    run_clog("run", str(f), "--store", str(tmp_path / "ref-store"), "--no-progress", cwd=tmp_path,
             check=True)
    cfile = tmp_path / "claims.yaml"
    cfile.write_text(HEAD + CLAIM.format(id="reference", campaigns="ref-store", stat="P",
                                         rules="      - {at_least: 6, of: 6, at: {w_d: 1.8, phi: 0.14}}\n"))
    doc = tmp_path / "page.md"
    assert reproduction.main([str(tmp_path / "ref-store"), "--claims", str(cfile), "--doc", str(doc),
                              "--local", str(tmp_path / "none")]) == 0
    row = next(l for l in doc.read_text().splitlines() if l.startswith("| **reference"))
    assert "| ref-store |" in row and "/6, P" in row and "paper scene" in row
    cells = [c.strip() for c in row.split("|")]
    assert cells[8] in (V.REPRODUCED, V.NOT_REPRODUCED) and cells[9].startswith("at_least: ")


def test_a_tier_that_snaps_the_geometry_shows_the_realised_width():
    cl = claims(("w", "a", "P", [CLOG.replace("2.2", "2.6")]))
    ds = counts_ds("a", {(0, 0): (2, 20)}, 20, w=(2.6,), phi=(0.36,), fidelity="screening")
    ds["derived_w_d_effective"] = (("w_d", "phi"), [[2.6667]])
    ds["derived_a_d_effective"] = (("w_d", "phi"), [[0.1667]])
    assert "(realised w/d 2.667, a/d 0.167)" in V.evaluate(cl, {"a": ds})[0].ours
    ds["derived_w_d_effective"] = (("w_d", "phi"), [[2.6]])
    ds["derived_a_d_effective"] = (("w_d", "phi"), [[0.1]])
    assert "realised" not in V.evaluate(cl, {"a": ds})[0].ours


ARCH_RULE = "{arch_n_in: [2, 3], share: 0.5, of: 5, at: {w_d: 1.8}}"


def arch_ds(sizes, *, census=True):
    """One w/d, one φ̄: a done, clogged trial per entry of ``sizes`` (its arch_n; -1 not
    censused, 0 no spanning set), then two done trials that did not clog."""
    n = len(sizes) + 2
    ds = counts_ds("a", {(0, 0): (len(sizes), n)}, n)
    if census:
        arch = np.full(ds["clogged"].shape, -1, dtype=np.int32)
        arch[0, 0, :len(sizes)] = sizes
        ds["arch_n"] = (ds["clogged"].dims, arch)
    return ds


@pytest.mark.parametrize("sizes, verdict, share", [
    ([2, 3, 3, 2, 4], V.REPRODUCED, "4/5"),
    ([2, 4, 4, 5, 3], V.NOT_REPRODUCED, "2/5"),
    ([3, 3, 3, -1, -1], V.NOT_ENOUGH, "3/3"),        # only 3 censused clogs: fewer than 5
    ([2, 0, 0, 0, 3], V.NOT_REPRODUCED, "2/5"),      # no spanning set counts against
])
def test_arch_size_rule(sizes, verdict, share):
    cl = claims(("arch", "a", "arch_n", [ARCH_RULE]))
    row = V.evaluate(cl, {"a": arch_ds(sizes)})[0]
    assert row.verdict == verdict
    assert f"n in {{2/3}}: {share}" in row.ours
    hist = V.arch_sizes(arch_ds(sizes))[0]
    assert all(f"n {k}: {v}" in row.ours for k, v in hist.items() if k)
    assert ("not censused: 2" in row.ours) == (sizes.count(-1) == 2)


def test_arch_size_rule_without_a_census_is_not_enough_trials_and_the_page_says_so(tmp_path):
    cl = claims(("arch", "a", "arch_n", [ARCH_RULE]))
    row = V.evaluate(cl, {"a": arch_ds([2, 3], census=False)})[0]
    assert row.verdict == V.NOT_ENOUGH and "no arch census" in row.ours
    lines = reproduction.arch_section({"a": arch_ds([2, 3, 3, -1])})
    table = [l for l in lines if l.startswith("| a")]
    assert table == ["| a (paper) | 1.8 | 3 | n 2: 1, n 3: 2, not censused: 1 |"]


def _pool_claims():
    text = HEAD + CLAIM.format(id="ref", campaigns="a, b", stat="P",
                               rules=f"      - {AT_LEAST}\n") + "    pooled: [[a, b]]\n"
    return parse_claims(text, source="test.yaml")


def _seeded(ds, offset):
    ds["seed"].values[...] = np.arange(ds["seed"].size).reshape(ds["seed"].shape) + offset
    return ds


def test_pooled_campaigns_of_one_scene_decide_together():
    # 0/4 and 0/1 alone leave "≥ 6 of 10" open; pooled, 0/5 cannot reach 6 clogs of 10
    a = _seeded(counts_ds("a", {(0, 0): (0, 4)}, 4), 0)
    b = _seeded(counts_ds("b", {(0, 0): (0, 1)}, 10), 100)
    rows = V.evaluate(_pool_claims(), {"a": a, "b": b})
    assert [(r.campaign, r.verdict, r.n) for r in rows] == [
        ("a", V.NOT_ENOUGH, 4), ("b", V.NOT_ENOUGH, 1), ("a + b (pooled)", V.NOT_REPRODUCED, 5)]
    assert "0/5" in rows[2].ours and "0/4 a + 0/1 b" in rows[2].ours


@pytest.mark.parametrize("spoil, why", [
    (lambda b: b.attrs.update(fidelity="screening"), "differs from a in fidelity"),
    (lambda b: b["derived_tau"].values.__setitem__(..., 0.5), "differs from a in derived_tau"),
    (lambda b: b.attrs.update(campaign_yaml="name: b\nscene: {mapping: tclb}\n"), "campaign.scene"),
    (lambda b: _seeded(b, 3), "shares a seed"),
])
def test_a_pool_whose_campaigns_differ_or_share_a_seed_is_not_pooled(spoil, why):
    a = _seeded(counts_ds("a", {(0, 0): (0, 4)}, 4), 0)
    b = _seeded(counts_ds("b", {(0, 0): (0, 1)}, 10), 100)
    a.attrs["campaign_yaml"] = b.attrs["campaign_yaml"] = "name: x\nseed: 1\nscene: {fidelity: paper}\n"
    spoil(b)
    row = V.evaluate(_pool_claims(), {"a": a, "b": b})[2]
    assert row.verdict == V.NOT_ENOUGH and "not pooled" in row.ours and why in row.ours, row.ours


def test_page_lists_the_ablations_of_a_claim_from_its_study(tmp_path, monkeypatch):
    """A claim's ``ablations`` study: the page gives each comparison's P on both sides with its
    interval, recomputed from the study's stores, under the claim's verdict."""
    from tests.test_reference_case_page import STUDY, _store
    monkeypatch.chdir(tmp_path)
    _store(tmp_path, "base", 0.10)
    (tmp_path / "study.yaml").write_text(STUDY)
    cfile = tmp_path / "claims.yaml"
    cfile.write_text(HEAD + CLAIM.format(id="reference", campaigns="base", stat="P",
                                         rules=f"      - {AT_LEAST}\n") + "    ablations: study.yaml\n")
    doc = tmp_path / "page.md"
    assert reproduction.main([str(tmp_path / "base"), "--claims", str(cfile), "--doc", str(doc),
                              "--local", str(tmp_path / "none")]) == 0
    sec = doc.read_text().split("## Ablations of claim reference")[1].split("\n## ")[0]
    assert "Verdicts: base: " in sec and "`study.yaml`" in sec
    assert "- **Not enough trials on both sides:**\n  - missing store" in sec
    assert "w/d 1.7 vs 1.8, φ̄ 0.07: " in sec and "/6 → " in sec and "difference " in sec
    (tmp_path / "study.yaml").write_text("title: x\nsections:\n  - {title: a, stor: b}\n")
    doc.unlink()
    assert reproduction.main([str(tmp_path / "base"), "--claims", str(cfile), "--doc", str(doc),
                              "--local", str(tmp_path / "none")]) == 2
    assert not doc.exists()


def test_count_points_are_markers_labelled_with_their_counts():
    # a P figure draws each measured point with its Wilson interval and "clogged/done", and no
    # line between points (which would read as P at φ̄ no trial ran); points without trials drop
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from analysis.reproduction import _count_points
    fig, ax = plt.subplots()
    _count_points(ax, [(0.07, 0, 4), (0.10, 0, 0), (0.14, 1, 1)], 0, 0.001, "x")
    assert sorted(t.get_text() for t in ax.texts) == ["0/4", "1/1"]
    data_line = ax.lines[0]
    assert data_line.get_linestyle() == "None" and list(data_line.get_xdata()) == [0.07, 0.14]
    lo, hi = V.wilson(0, 4)
    seg = ax.collections[0].get_segments()[0]          # the first point's error bar
    assert seg[0][1] == pytest.approx(lo) and seg[1][1] == pytest.approx(hi)
    plt.close(fig)
