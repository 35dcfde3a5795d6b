"""Multi-parameter fit of (4.1) over several axes."""
import numpy as np
import statsmodels.api as sm

from analysis.multifit import fit_multi, separated_lp
from analysis_data import PHIS, make_dataset


def test_recovers_linear_log_odds_over_phi_and_w_d_and_matches_statsmodels():
    a, b, s = 0.05, 0.08, 0.03          # φ̄50 = a + b w/d  →  logit = (φ̄ − a − b w/d)/s
    ds, _ = make_dataset(axes={"w_d": [1.2, 1.5, 1.8, 2.1, 2.4]}, trials=60, width=s,
                         phi50=lambda c: a + b * c["w_d"], seed=4)
    mf = fit_multi(ds)
    assert mf.names == ["const", "phi", "w_d"] and mf.method == "mle" and not mf.separated
    tab = mf.table
    truth = {"const": -a / s, "phi": 1 / s, "w_d": -b / s}
    for _, row in tab.iterrows():
        assert row.ci_lo <= truth[row.term] <= row.ci_hi, row.term
    # statsmodels on the raw 0/1 trials gives the same coefficients and standard errors
    df = ds[["clogged"]].to_dataframe().reset_index()
    X = sm.add_constant(df[["phi", "w_d"]].to_numpy(float))
    ref = sm.Logit(df.clogged.to_numpy(float), X).fit(disp=0)
    np.testing.assert_allclose(mf.beta, ref.params, rtol=1e-6)
    np.testing.assert_allclose(mf.se, ref.bse, rtol=1e-5)
    # φ̄5 at a given w/d from the multi-fit is near the truth
    t5 = a + b * 1.8 + s * np.log(0.05 / 0.95)
    assert abs(float(mf.phi_at(0.05, w_d=1.8)) - t5) < 0.01
    assert tab.attrs["synthetic"] == "yes"


def test_separated_campaign_uses_firth_and_says_so():
    ds, _ = make_dataset(axes={"mu": [0.6, 1.0]}, overrides={(0,): "separated", (1,): "separated"},
                         seed=2)
    mf = fit_multi(ds, axes=["phi", "mu"])
    assert mf.separated and mf.method == "firth"
    assert np.all(np.isfinite(mf.beta)) and np.all(np.isfinite(mf.se))
    assert set(mf.table.method) == {"firth"}
    # phi_at lands in the gap between the last all-0 and first all-1 φ̄
    assert PHIS[4] < float(mf.phi_at(0.5, mu=0.8)) < PHIS[5]


def test_lp_separation_check():
    X = np.column_stack([np.ones(4), [0.1, 0.2, 0.3, 0.4]])
    m = np.full(4, 5.0)
    assert separated_lp(X, np.array([0, 0, 5, 5.0]), m)
    assert separated_lp(X, np.array([0, 0, 2, 5.0]), m)          # quasi-complete
    assert not separated_lp(X, np.array([0, 2, 1, 5.0]), m)


def _only_first_w_d_finished(ds):
    """A partial store: every trial at the second and later w/d still pending."""
    st = ds["status"].values.copy()
    st[1:] = "pending"
    out = ds.copy()
    out["status"] = (ds["status"].dims, st)
    out["clogged"] = ds["clogged"].where(out["status"] == "done", False)
    return out


def test_axis_constant_in_the_finished_trials_is_dropped_and_said_to_be():
    ds, _ = make_dataset(axes={"w_d": [1.2, 1.8, 2.4]}, trials=10, seed=7,
                         phi50=lambda c: 0.05 + 0.08 * c["w_d"])
    part = _only_first_w_d_finished(ds)
    mf = fit_multi(part)
    assert mf.names == ["const", "phi"], mf.names
    assert "w_d" in mf.dropped and "constant" in mf.dropped["w_d"] and "1.2" in mf.dropped["w_d"]
    tab = mf.table.set_index("term")
    assert not tab.loc["w_d", "identified"] and np.isnan(tab.loc["w_d", "coef"])
    assert np.isnan(tab.loc["w_d", "p"]) and "dropped" in tab.loc["w_d", "note"]
    assert tab.loc[["const", "phi"], "identified"].all()
    # const and φ̄ are the per-combination fit of w/d 1.2 alone (nothing split between const and w_d)
    one = part.isel(w_d=[0])
    ref = fit_multi(one, axes=["phi"])
    np.testing.assert_allclose(mf.beta, ref.beta, rtol=1e-8)
    np.testing.assert_allclose(mf.se, ref.se, rtol=1e-6)
    assert "w_d" in mf.describe_dropped()


def test_axes_that_vary_together_keep_only_the_first():
    ds, _ = make_dataset(zipped={"w_d__St": {"w_d": [1.8, 2.4], "St": [0.1, 0.2]}}, trials=10,
                         seed=8, phi50=lambda c: 0.05 + 0.08 * c["w_d"])
    mf = fit_multi(ds, axes=["phi", "w_d", "St"])
    assert mf.names == ["const", "phi", "w_d"] and "linear function" in mf.dropped["St"]
    assert np.all(np.isfinite(mf.se))


def test_phi_dropped_means_no_phi_at():
    import pytest
    ds, _ = make_dataset(axes={"w_d": [1.2, 1.8]}, phis=[0.2], trials=10, seed=9, width=0.5)
    mf = fit_multi(ds, axes=["phi", "w_d"])
    assert "phi" in mf.dropped
    with pytest.raises(ValueError, match="φ̄ has no coefficient"):
        mf.phi_at(0.05, w_d=1.2)


def test_report_says_which_terms_were_dropped(tmp_path):
    from analysis.fit import fit_dataset
    from analysis.report import write_report
    ds, _ = make_dataset(axes={"w_d": [1.2, 1.8, 2.4]}, trials=6, seed=7)
    part = _only_first_w_d_finished(ds)
    html = write_report(part, fit_dataset(part, n_boot=0), tmp_path / "r", survival=False,
                        max_combos=1).read_text()
    assert "Dropped, not identifiable from the finished trials: w_d (constant" in html
