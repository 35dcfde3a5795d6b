"""analysis.reference_case: the reference-case page from collected stores (a real synthetic
campaign run through the CLI), its comparisons and arch-hold table, and its bad-input behaviour."""
from __future__ import annotations

import json

import numpy as np

from analysis import reference_case as rc
from analysis import reference_pairs as rp
from tests.campaign_helpers import run_clog

CAMPAIGN = """\
name: {name}
seed: 5
trials: 6
model: synthetic-logistic
synthetic: {{phi50: {phi50}, width: 0.02}}
grid:
  phi: [0.07, 0.14]
  w_d: [1.8, 1.7]
"""

STUDY = """\
title: "Reference case (test)"
sections:
  - title: Baseline
    store: base
comparisons:
  - label: "w/d 1.7 vs 1.8"
    a: {store: base, select: {w_d: 1.8}}
    b: {store: base, select: {w_d: 1.7}}
  - label: "missing store"
    a: {store: base, select: {w_d: 1.8}}
    b: {store: nowhere}
"""


def _store(tmp_path, name, phi50):
    f = tmp_path / f"{name}.yaml"
    f.write_text(CAMPAIGN.format(name=name, phi50=phi50))
    run_clog("run", str(f), "--store", str(tmp_path / name), "--no-progress", cwd=tmp_path, check=True)
    return tmp_path / name


def test_page_counts_each_point_and_compares_on_the_same_phi(tmp_path):
    import xarray as xr
    _store(tmp_path, "base", 0.10)
    (tmp_path / "study.yaml").write_text(STUDY)
    arch = [{"name": "dem_arch_paper_line_off0_mu1", "value": 0.05, "passed": True,
             "details": {"Wr_d": 1.9, "a_d": 0.1, "mu": 1.0, "config": "line", "load_F_St": 10.0,
                         "outcome": "holds", "expected": "holds", "capture_offset_d": 0.43589}}]
    (tmp_path / "arch.json").write_text(json.dumps(arch))
    doc = tmp_path / "out" / "page.md"
    doc.parent.mkdir()
    assert rc.main([str(tmp_path / "study.yaml"), "--root", str(tmp_path), "--arch-json",
                    str(tmp_path / "arch.json"), "--doc", str(doc)]) == 0
    text = doc.read_text()
    ds = xr.open_dataset(tmp_path / "base" / "dataset.nc")
    # each (w_d, φ̄) cell: clogged / done as the dataset has it
    for w in (1.8, 1.7):
        for phi in (0.07, 0.14):
            k = int(ds["clogged"].sel(w_d=w, phi=phi).sum())
            assert f"| w_d {w:g} | not recorded | {phi:g} | {k} / 6 | 0 | 0 |" in text
    a = int(ds["clogged"].sel(w_d=1.8, phi=0.14).sum())
    b = int(ds["clogged"].sel(w_d=1.7, phi=0.14).sum())
    assert f"| w/d 1.7 vs 1.8 | 0.14 | {a}/6 | {b}/6 | {(b - a) / 6:+.2f} |" in text
    assert "| missing store | – | no data yet |" in text
    # the computed summary: each comparison and φ̄ in the list its Newcombe interval puts it in
    from analysis.tiers import compare
    from analysis.reference_case import point_cells
    moves = text.split("## What moves P so far")[1].split("\n## ")[0]
    lines, head = {}, None
    for ln in moves.splitlines():
        if ln.startswith("- **"):
            head = ln.split(":**")[0]
            lines[head] = ""
        elif ln.startswith("  - ") and head:
            lines[head] += ln[4:] + "\n"
    for phi in (0.07, 0.14):
        ca = {c.phi: c for c in point_cells(ds, {"w_d": 1.8})}[phi]
        cb = {c.phi: c for c in point_cells(ds, {"w_d": 1.7})}[phi]
        k = compare(ca, cb)
        item = (f"w/d 1.7 vs 1.8, φ̄ {phi:g}: {ca.clogged}/6 → {cb.clogged}/6, difference "
                f"{k.diff:+.2f} [{k.diff_ci[0]:+.2f}, {k.diff_ci[1]:+.2f}]\n")
        which = ("- **Moves P (the interval excludes 0)" if k.diff_ci[0] > 0 or k.diff_ci[1] < 0
                 else "- **Not excluded either way")
        assert item in lines[which], (item, lines)
    assert "missing store" in lines["- **Not enough trials on both sides"]
    assert text.index("## At a glance") < text.index("## What moves P so far") < text.index("Store `base`")
    # the summary table at the top: the same counts, one row per section, point and φ̄
    glance = text.split("## At a glance")[1].split("\n## ")[0]
    for w in (1.8, 1.7):
        for phi in (0.07, 0.14):
            k = int(ds["clogged"].sel(w_d=w, phi=phi).sum())
            assert f" | w_d {w:g} | not recorded | {phi:g} | {k} / 6 | " in glance
    assert text.index("## At a glance") < text.index("Store `base`")
    assert "| dem_arch_paper_line_off0_mu1 | W_r 1.900 d, a 0.100 d, capture ±0.436 d | 1 | line | 10 | holds |" in text
    assert (doc.parent / "page" / "base-exits.png").is_file()
    assert (doc.parent / "page" / "base-velocity.png").is_file()
    assert "Arches during the trials" not in text        # the synthetic model records none
    # with the arch timeline recorded: one row per point and φ̄ with each done trial's counts
    import numpy as np
    ds = ds.load()
    shape = ds["clogged"].shape
    ds["arches_formed"] = (ds["clogged"].dims, np.full(shape, -1, np.int32))
    for name, fill in (("arches_broken", -1), ("arches_broke_at_coulomb_limit", -1),
                       ("arch_lifetime_D_median", np.nan)):
        ds[name] = (ds["clogged"].dims, np.full(shape, fill))
    cell = dict(w_d=1.8, phi=0.14)
    ds["arches_formed"].loc[cell] = [3, 5, -1, -1, -1, -1]
    ds["arches_broken"].loc[cell] = [2, 4, -1, -1, -1, -1]
    ds["arches_broke_at_coulomb_limit"].loc[cell] = [1, 0, -1, -1, -1, -1]
    ds["arch_lifetime_D_median"].loc[cell] = [0.5, 1.25, np.nan, np.nan, np.nan, np.nan]
    rows = rc.arch_timeline_rows(ds)
    d_end = ds["D_end"].sel(**cell).values[:2]
    rate = f"{30 / d_end[0]:.1f}, {50 / d_end[1]:.1f}"      # formed per 10 D̄ to the trial's end
    assert rows[-1] == ("| w_d 1.8 | 0.14 | 2 | 3, 5 | 2, 4 | 1, 0 | not recorded, not recorded | 0.50, 1.25 "
                        f"| not recorded, not recorded | not recorded, not recorded | {rate} |")
    ds["arches_broke_in_place"] = (ds["clogged"].dims, np.full(shape, -1, np.int32))
    ds["arches_broke_in_place"].loc[cell] = [2, -1, -1, -1, -1, -1]
    rows = rc.arch_timeline_rows(ds)
    ds["arch_span_cover_max"] = (ds["clogged"].dims, np.full(shape, np.nan))
    ds["arch_span_cover_max"].loc[cell] = [0.4, np.nan, np.nan, np.nan, np.nan, np.nan]
    for name, fill, vals in (("arches_standing_formed", -1, [1, -1]), ("arches_standing_failed", -1, [1, -1]),
                             ("arch_standing_lifetime_D_median", np.nan, [2.5, np.nan])):
        ds[name] = (ds["clogged"].dims, np.full(shape, fill))
        ds[name].loc[cell] = vals + [fill] * 4
    rows = rc.arch_timeline_rows(ds)
    assert rows[-3] == ("| w_d 1.8 | 0.14 | 2 | 3, 5 | 2, 4 | 1, 0 | 2, not recorded | 0.50, 1.25 "
                        f"| 0.40, not recorded | 1/1 (2.50), not recorded | {rate} |")
    assert rows[-1].startswith("Over the trials that record the break's mode: 2 of 2 breaks were in place;")
    assert sum(r.startswith("| w_d") for r in rows) == 1
    assert "Generated by `python -m analysis.reference_case`" in text


def test_bad_study_is_one_line_exit_2_nothing_written(tmp_path, capsys):
    (tmp_path / "study.yaml").write_text("title: x\nsections:\n  - {title: a, stor: b}\n")
    doc = tmp_path / "page.md"
    assert rc.main([str(tmp_path / "study.yaml"), "--doc", str(doc)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "sections.0" in err
    assert not doc.exists() and not (tmp_path / "page").exists()


def test_comparison_trial_by_trial_pairs_equal_seeds_and_counts_discordant_pairs(tmp_path):
    """Two campaigns that differ only in what a trial does (here the synthetic model's φ̄50) run
    the same seeds under seeds: point: every (φ̄, trial) of a point is a pair, and the sign test
    counts the pairs where exactly one side clogged. Two grid points (w/d 1.7 and 1.8) are not
    paired: seeds: point pairs campaigns, not points."""
    import xarray as xr
    for name, phi50 in (("base", 0.10), ("var", 0.13)):
        f = tmp_path / f"{name}.yaml"
        f.write_text(CAMPAIGN.format(name=name, phi50=phi50) + "seeds: point\n")
        run_clog("run", str(f), "--store", str(tmp_path / name), "--no-progress", cwd=tmp_path, check=True)
    (tmp_path / "study.yaml").write_text(STUDY + """  - label: "later clogging"
    a: {store: base, select: {w_d: 1.8}}
    b: {store: var, select: {w_d: 1.8}}
""")
    doc = tmp_path / "page.md"
    assert rc.main([str(tmp_path / "study.yaml"), "--root", str(tmp_path), "--doc", str(doc)]) == 0
    text = doc.read_text()
    da = xr.open_dataset(tmp_path / "base" / "dataset.nc").sel(w_d=1.8)
    db = xr.open_dataset(tmp_path / "var" / "dataset.nc").sel(w_d=1.8)
    assert (da["seed"].values == db["seed"].values).all()
    a, b = da["clogged"].values.astype(bool), db["clogged"].values.astype(bool)
    seed = int(da["seed"].sel(phi=0.07, trial=0))
    assert f"| later clogging | 0.07 | {seed} | " in text
    up, down = int((b & ~a).sum()), int((a & ~b).sum())
    assert (f"- later clogging: 12 pair(s) done on both sides; the variant clogged where the "
            f"baseline did not in {up}, the reverse in {down}") in text
    # time to clog: the variant (higher φ̄50) should clog later where the order can be told
    ta = np.where(a, da["D_clog"].values, da["D_end"].values)
    tb = np.where(b, db["D_clog"].values, db["D_end"].values)
    b_first = int(((b & a & (tb < ta)) | (b & ~a & (tb <= ta))).sum())
    a_first = int(((a & b & (ta < tb)) | (a & ~b & (ta <= tb))).sum())
    assert (f"the variant clogged first in {b_first} of {a_first + b_first} ordered pair(s), "
            f"the baseline in {a_first}") in text
    assert "| w/d 1.7 vs 1.8 | 0.07 | " + str(seed) not in text      # not a pair
    assert (tmp_path / "page" / "pair-later-clogging.png").is_file()
    assert "](page/pair-later-clogging.png)" in text
    assert "Pooled" not in text                   # no comparison names a pool
    # the same variant compared at each φ̄ on its own, both in one pool: the pooled line sums them
    (tmp_path / "study.yaml").write_text(STUDY + "".join(f"""  - label: "later at {phi}"
    a: {{store: base, select: {{w_d: 1.8, phi: {phi}}}}}
    b: {{store: var, select: {{w_d: 1.8, phi: {phi}}}}}
    pool: "later clogging"
""" for phi in (0.07, 0.14)))
    assert rc.main([str(tmp_path / "study.yaml"), "--root", str(tmp_path), "--doc", str(doc)]) == 0
    text = doc.read_text()
    from scipy.stats import binomtest
    p_up = binomtest(up, up + down, 0.5).pvalue if up + down else 1.0
    p_first = binomtest(b_first, a_first + b_first, 0.5).pvalue
    assert (f"- **Pooled, later clogging** (2 comparisons: later at 0.07; later at 0.14): 12 pair(s) "
            f"done on both sides; the variant clogged where the baseline did not in {up}, the "
            f"reverse in {down} (exact sign test p = {p_up:.3g}); the variant clogged first in "
            f"{b_first} of {a_first + b_first} ordered pair(s) (exact sign test p = {p_first:.3g}).") in text


def test_first_to_clog_orders_pairs_and_respects_censoring():
    """(clogged, D̄): D̄ at the clog, or the D̄ a trial that did not clog reached."""
    assert rp.first_to_clog((True, 30.0), (True, 87.0)) == "a"
    assert rp.first_to_clog((True, 87.0), (True, 30.0)) == "b"
    assert rp.first_to_clog((True, 120.0), (False, 200.0)) == "a"
    assert rp.first_to_clog((False, 200.0), (True, 150.0)) == "b"
    assert rp.first_to_clog((False, 200.0), (False, 200.0)) is None
    assert rp.first_to_clog((True, 50.0), (False, 40.0)) is None    # stopped before the clog
    assert rp.first_to_clog((True, 50.0), (True, 50.0)) is None


def test_paired_table_without_any_pair_says_so():
    """A study whose comparisons share no seed gets one line instead of an empty table."""
    study = rc.Study(title="t", sections=[], comparisons=[])
    assert rp.paired_rows(study, lambda s: None) == ["", "No comparison has a seed run on both sides yet."]


def test_pair_figures_of_labels_alike_up_to_the_cut_do_not_collide():
    """The same comparison at two φ̄ has labels that differ only at their ends: their figure
    names must differ (a cut at 60 characters once made the second overwrite the first)."""
    a = "the paper's code's PSM sharing rule vs this solver's (screening, snapped w/d 1.833)"
    b = a + ", φ̄ 0.07"
    sa, sb = rp.figure_slug(a), rp.figure_slug(b)
    assert sa != sb and len(sa) <= 60 and len(sb) <= 60
    assert sa.startswith("the-paper-s-code-s-psm-sharing-rule")
    assert rp.figure_slug("w/d 1.7 vs 1.8") == "w-d-1-7-vs-1-8"      # short labels keep their name


def test_health_series_get_a_figure_only_where_recorded(tmp_path):
    """A store whose trials carry a health series (hs_*) gets the max |ρ − 1| figure, on a log
    axis, the failed trial drawn too; a store without one (the synthetic model) does not."""
    import xarray as xr
    _store(tmp_path, "base", 0.10)
    (tmp_path / "study.yaml").write_text(STUDY)
    doc = tmp_path / "out" / "page.md"
    doc.parent.mkdir()
    assert rc.main([str(tmp_path / "study.yaml"), "--root", str(tmp_path), "--doc", str(doc)]) == 0
    assert "-health.png" not in doc.read_text()
    f = tmp_path / "base" / "dataset.nc"
    with xr.open_dataset(f) as ds:
        ds = ds.load()
    assert not rc.has_health(ds)
    shape = ds["clogged"].shape + (3,)
    dims = ds["clogged"].dims + ("health_sample",)
    ds["hs_t"] = (dims, np.broadcast_to([1e-3, 2e-3, 3e-3], shape).copy())
    dev = np.full(shape, np.nan)
    dev[0, 0, 0] = [1e-3, 1e-2, 1.8]
    ds["hs_rho_dev_max"] = (dims, dev)
    ds["status"].values[0, 0, 0] = "failed"
    free = np.full(shape, np.nan)
    free[0, 0, 0] = [1e-3, 2e-3, 2e-3]             # the excursion was in a particle's interior
    ds["hs_rho_dev_free_max"] = (dims, free)
    ds.to_netcdf(f)
    assert rc.has_health(ds)
    assert rc.main([str(tmp_path / "study.yaml"), "--root", str(tmp_path), "--doc", str(doc)]) == 0
    assert "(page/base-health.png)" in doc.read_text()
    assert (doc.parent / "page" / "base-health.png").stat().st_size > 0


def test_rule_force_section_renders_the_tools_json_and_a_bad_file_is_exit_2(tmp_path, capsys):
    """--rule-json (tools/sharing_rule_forces.py --json): a section with one row per group, its
    numbers and ratios as the JSON has them, the provenance line and the totals; without it the
    section is absent; an unreadable file is one line naming the option, exit 2, nothing written."""
    _store(tmp_path, "base", 0.10)
    (tmp_path / "study.yaml").write_text(STUDY)
    rf = {"generated": {"command": "tools/sharing_rule_forces.py records/x", "utc": "2026-12-24",
                        "code_version": "0.1.0+gabc"},
          "store": "records/x", "trial": 1, "params": {"w_d": 1.8, "phi": 0.14, "G": 8e6},
          "step": 404936, "next_D": 139.0, "particles": 223,
          "groups": [{"group": "stationary", "contacts": ">=3", "n": 59, "Fz_linear": 1.226e-07,
                      "Fz_tclb": 1.497e-07, "Fz_ratio": 1.221, "Fz_ratio_split": 0.986,
                      "F_ratio_median": 1.215}],
          "Fz_ratio_all": 1.35, "Fz_ratio_all_split": 1.023}
    (tmp_path / "rf.json").write_text(json.dumps(rf))
    assert not rc.plot_rule_deposit(rf, tmp_path / "none.png")    # no per-particle state: none
    doc = tmp_path / "out" / "page.md"
    doc.parent.mkdir()
    args = [str(tmp_path / "study.yaml"), "--root", str(tmp_path), "--doc", str(doc)]
    assert rc.main(args) == 0
    assert "## What the sharing rules give" not in doc.read_text()
    assert rc.main(args + ["--rule-json", str(tmp_path / "rf.json")]) == 0
    text = doc.read_text()
    sec = text.split("## What the sharing rules give a deposit's particles")[1].split("\n## ")[0]
    assert "| stationary | >=3 | 59 | +1.226e-07 | +1.497e-07 | 1.221 | 0.986 | 1.215 |" in sec
    assert "Generated by `tools/sharing_rule_forces.py records/x` (2026-12-24, code 0.1.0+gabc)" in sec
    assert "step 404936 (D̄ ≈ 138)" in sec and "1.350×" in sec and "1.023×" in sec
    assert "sharing-rule-deposit.png" not in sec
    # with the per-particle state: the plan and side view figure, referenced from the section
    rf["particles_state"] = {"x_d": [0.6, 1.3], "y_d": [2.0, 2.9], "z_d": [9.0, 9.1],
                             "speed_v": [0.001, 0.8], "contacts": [1, 1], "F_ratio_tclb": [1.2, 1.0]}
    rf["cell"] = {"x_hi_d": 1.9, "h_d": 15.0, "l_d": 20.0, "stationary_v": 0.01,
                  "ridges_d": [[0.0, 0.1, 0.0, 15.0, 9.5, 10.5], [1.8, 1.9, 0.0, 15.0, 9.5, 10.5]]}
    (tmp_path / "rf.json").write_text(json.dumps(rf))
    assert rc.main(args + ["--rule-json", str(tmp_path / "rf.json")]) == 0
    assert "(page/sharing-rule-deposit.png)" in doc.read_text()
    assert (doc.parent / "page" / "sharing-rule-deposit.png").stat().st_size > 0
    doc.unlink()
    (tmp_path / "bad.json").write_text("{not json")
    assert rc.main(args + ["--rule-json", str(tmp_path / "bad.json")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: --rule-json:") and not doc.exists()


def test_a_failed_trial_reads_with_how_far_it_ran_and_its_diagnosis(tmp_path):
    import xarray as xr
    _store(tmp_path, "base", 0.10)
    ds = xr.open_dataset(tmp_path / "base" / "dataset.nc").load()
    assert rc.failed_rows(ds) == []
    cell = dict(w_d=1.7, phi=0.07, trial=4)
    for k in ("status", "failure_reason"):            # fixed-width strings would truncate
        ds[k] = ds[k].astype(object)
    ds["status"].loc[cell] = "failed"
    ds["failure_reason"].loc[cell] = "fluid local fluid density 1.8 at node (2, 40, 138)"
    ds["D_end"].loc[cell] = 170.94
    ex = ds["ts_exits"].sel(**cell).values
    rows = rc.failed_rows(ds)
    assert rows[1].startswith("Failed trials")
    assert rows[-1] == (f"- w_d 1.7, φ̄ 0.07, trial 4: stopped at D̄ 170.9 after {np.nanmax(ex):.0f} exits, "
                        "not clogged by then: fluid local fluid density 1.8 at node (2, 40, 138)")


def test_a_section_can_show_one_point_of_a_sweep(tmp_path):
    _store(tmp_path, "base", 0.10)
    study = STUDY.replace("    store: base\ncomparisons:", "    store: base\n  - title: Only phi 0.07\n"
                          "    store: base\n    select: {phi: 0.07, w_d: 1.8}\ncomparisons:")
    (tmp_path / "study.yaml").write_text(study)
    doc = tmp_path / "page.md"
    assert rc.main([str(tmp_path / "study.yaml"), "--root", str(tmp_path), "--doc", str(doc)]) == 0
    sec = doc.read_text().split("## Only phi 0.07")[1].split("\n## ")[0]
    rows = [ln for ln in sec.splitlines() if ln.startswith("| w_d")]
    assert len(rows) == 1 and rows[0].startswith("| w_d 1.8 | not recorded | 0.07 | "), rows
