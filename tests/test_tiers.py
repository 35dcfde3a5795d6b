"""analysis.tiers on synthetic datasets: cells, Wilson intervals, exact tests, the statement and
the generated page."""
from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr
from scipy import stats

from analysis import tiers

RES = {"paper": 10, "standard": 8, "screening": 6}


def make_ds(tier, clogged_by_phi, *, w_d=1.8, Ad_w=0.0, failed_by_phi=None, n=None,
            differs="h_d=2.0 (paper 15.0)"):
    """A collected-style dataset with dims (w_d, Ad_w, phi, trial): clogged_by_phi[φ] = outcome list."""
    phis = sorted(clogged_by_phi)
    n = n or max(len(v) for v in clogged_by_phi.values())
    shape = (1, 1, len(phis), n)
    clog = np.zeros(shape, bool)
    status = np.full(shape, "pending", dtype=object)
    pa = np.full(shape, np.nan)
    wt = np.full(shape, np.nan)
    for i, phi in enumerate(phis):
        outs = clogged_by_phi[phi]
        clog[0, 0, i, :len(outs)] = outs
        status[0, 0, i, :len(outs)] = "done"
        pa[0, 0, i, :len(outs)] = phi * 0.9
        wt[0, 0, i, :len(outs)] = 10.0
        for j in (failed_by_phi or {}).get(phi, []):
            status[0, 0, i, j] = "failed"
            clog[0, 0, i, j] = False
    dims = ("w_d", "Ad_w", "phi", "trial")
    return xr.Dataset(
        {"clogged": (dims, clog), "status": (dims, status.astype(str)),
         "phi_achieved": (dims, pa), "wall_time": (dims, wt)},
        coords={"w_d": [w_d], "Ad_w": [Ad_w], "phi": phis, "trial": np.arange(n)},
        attrs={"fidelity": tier, "numerics_resolution": RES[tier], "numerics_collision": "bgk",
               "numerics_tau": 1.0, "numerics_precision": "f64", "campaign_name": f"tc-{tier}",
               "reduced_scene": "yes", "reduced_scene_differs": differs})


def outcomes(k, n):
    return [True] * k + [False] * (n - k)


def test_cells_count_done_clogged_failed_and_pending():
    ds = make_ds("screening", {0.2: outcomes(7, 20), 0.3: outcomes(3, 5)}, n=20,
                 failed_by_phi={0.2: [19]})
    c = {x.phi: x for x in tiers.cells_of(ds)}
    assert (c[0.2].clogged, c[0.2].done, c[0.2].failed, c[0.2].pending) == (7, 19, 1, 0)
    assert (c[0.3].clogged, c[0.3].done, c[0.3].failed, c[0.3].pending) == (3, 5, 0, 15)
    assert c[0.2].p == pytest.approx(7 / 19)
    assert c[0.2].phi_achieved == pytest.approx(0.18) and c[0.2].wall_time == 10.0
    assert c[0.2].tier == "screening" and "d/δx 6" in c[0.2].numerics
    assert "w_d=1.8" in c[0.2].scene and "Ad_w=0" in c[0.2].scene and "h_d=2.0" in c[0.2].scene


def test_wilson_interval_matches_the_formula():
    c = tiers.Cell("s", 0.2, "paper", 7, 20, 0, 0, 0.2, 1.0, "x", "")
    z = stats.norm.ppf(0.975)
    p, n = 7 / 20, 20
    mid = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    lo, hi = c.wilson()
    assert lo == pytest.approx(mid - half, abs=1e-12) and hi == pytest.approx(mid + half, abs=1e-12)


def test_equal_tiers_do_not_change_p_and_very_different_ones_do():
    dss = [make_ds("paper", {0.2: outcomes(10, 20), 0.3: outcomes(2, 20)}),
           make_ds("standard", {0.2: outcomes(10, 20), 0.3: outcomes(19, 20)}),
           make_ds("screening", {0.2: outcomes(11, 20), 0.3: outcomes(18, 20)})]
    cells = [c for ds in dss for c in tiers.cells_of(ds)]
    comps = {(k.tier, k.phi): k for k in tiers.comparisons(cells)}
    assert set(comps) == {("standard", 0.2), ("standard", 0.3), ("screening", 0.2), ("screening", 0.3)}
    same = comps[("standard", 0.2)]
    assert same.p_fisher == pytest.approx(1.0) and not same.changes
    assert same.statement().startswith("changes P beyond sampling error: no (Fisher p = 1")
    big = comps[("standard", 0.3)]
    # Fisher two-sided of [[19, 1], [2, 18]], computed independently
    assert big.p_fisher == pytest.approx(stats.fisher_exact([[19, 1], [2, 18]])[1], rel=1e-12)
    assert big.p_fisher < 1e-6 and big.changes and "yes" in big.statement()
    assert big.diff == pytest.approx(0.85) and big.diff_ci[0] > 0.5 and big.diff_ci[1] <= 1.0
    assert 0 < big.p_barnard < 1e-6
    # Holm: adjusted ≥ raw, and the smallest raw p is multiplied by the number of tests
    ps = sorted(k.p_fisher for k in comps.values())
    assert min(k.p_holm for k in comps.values()) == pytest.approx(min(1.0, 4 * ps[0]))
    assert all(k.p_holm >= k.p_fisher for k in comps.values())


def test_all_or_nothing_outcomes_and_missing_reference():
    cells = (tiers.cells_of(make_ds("paper", {0.36: outcomes(20, 20)}))
             + tiers.cells_of(make_ds("screening", {0.36: outcomes(20, 20), 0.1: outcomes(0, 20)})))
    comps = tiers.comparisons(cells)
    assert len(comps) == 1                         # no paper cell at φ̄ 0.1
    assert comps[0].p_fisher == 1.0 and comps[0].p_barnard == 1.0 and not comps[0].changes
    text = tiers.render(cells, comps, ["a", "b"])
    assert "| 0.1 | screening |" in text and "0 / 20" in text


def test_scenes_are_kept_apart():
    cells = (tiers.cells_of(make_ds("paper", {0.2: outcomes(10, 20)}, w_d=1.8))
             + tiers.cells_of(make_ds("screening", {0.2: outcomes(10, 20)}, w_d=2.4, Ad_w=20.0)))
    assert tiers.comparisons(cells) == []
    assert len({c.scene for c in cells}) == 2


def test_page_is_generated_with_counts_and_short_cells(tmp_path):
    paths = []
    for t, ks in (("paper", (8, 3)), ("screening", (9, 12))):
        ds = make_ds(t, {0.2: outcomes(ks[0], 20), 0.3: outcomes(ks[1], 14)}, n=20)
        p = tmp_path / t
        p.mkdir()
        ds.to_netcdf(p / "dataset.nc")
        paths.append(str(p))
    doc = tmp_path / "tier-check.md"
    assert tiers.main(paths + ["--doc", str(doc), "--note", "Budget: test."]) == 0
    text = doc.read_text()
    assert text.startswith("# Clogging-level check of the fidelity tiers")
    assert "Budget: test." in text and "Do not edit by hand" in text
    assert "| 0.2 | paper | d/δx 10, BGK τ 1.0, f64 | – | 8 / 20 |" in text
    assert "| 0.3 | screening | d/δx 6, BGK τ 1.0, f64 | – | 12 / 14 | 0 | 6 |" in text
    assert "| 0.180 | – | 10.0 |" in text                     # no D_clog variable: "–"
    assert "changes P beyond sampling error: yes" in text      # 12/14 vs 3/14
    assert "fewer done trials" in text and "screening at φ̄ 0.3" in text and ": 14" in text
    assert tiers.main([str(tmp_path / "nowhere")]) == 2


def test_a_dataset_with_two_scenes_is_refused():
    ds = make_ds("paper", {0.2: outcomes(1, 2)})
    ds2 = xr.concat([ds, ds.assign_coords(w_d=[2.4])], dim="w_d")
    with pytest.raises(ValueError, match="w_d"):
        tiers.cells_of(ds2)


def test_lattice_geometry_from_the_collected_dataset(tmp_path):
    """The realised geometry comes from the dataset clog collect builds (no solver import): at
    d/δx 8, w = 1.8 d = 14.4 nodes snaps to 14 (1.75 d), a = 0.8 node to 1 (0.125 d)."""
    from clogcampaign.collect import build_dataset
    from clogcampaign.spec import parse_campaign
    from clogcampaign.store import Store
    text = ("name: t\nseed: 1\ntrials: 1\nscene: {fidelity: standard, h_d: 3, l_d: 8, "
            "ridge: {count: 2}, stop_D: 10}\ngrid: {w_d: 1.8, St: 0.3, phi: 0.2}\n")
    ds = build_dataset(parse_campaign(text), text, Store(tmp_path / "store"))
    assert tiers.lattice_geometry(ds) == "w/d 1.750, a/d 0.125, W_r 1.875 d"
    assert tiers.lattice_geometry(make_ds("standard", {0.2: outcomes(1, 2)})) == ""


def test_budget_table_from_the_datasets_attribute():
    import json
    ds = make_ds("paper", {0.2: outcomes(1, 2)})
    ds.attrs["fidelity_budget"] = json.dumps({"resolution": 10, "errors": {"sphere_drag": 0.12},
                                              "seconds_per_step": 0.05, "projected_trial_hours": 6.9})
    ds2 = make_ds("screening", {0.2: outcomes(1, 2)})
    ds2.attrs["fidelity_budget"] = "not measured (no fidelity_budget.json)"
    lines = tiers.budget_table(tiers.cells_of(ds) + tiers.cells_of(ds2))
    assert "| paper | 0.12 | 0.05 | 6.9 |" in lines
    assert any(x.startswith("| screening | – | not measured") for x in lines)


def test_d_at_clog_is_listed_for_clogged_trials_only():
    ds = make_ds("paper", {0.2: [True, False, True]})
    ds["D_clog"] = (ds["clogged"].dims, np.where(ds["clogged"].values, 1.0, np.nan))
    ds["D_clog"].values[0, 0, 0, 2] = 9.5
    (c,) = tiers.cells_of(ds)
    assert c.d_clog == (1.0, 9.5)
