"""Per-combination logistic fits: recovery, agreement with statsmodels, separation, censoring."""
from __future__ import annotations

import time
import warnings

import numpy as np
import pytest
import scipy.optimize
import statsmodels.api as sm
import xarray as xr

from analysis.bootstrap import bootstrap_phi
from analysis.fit import fit_combination, fit_dataset, fits_to_frame, prob_name
from analysis.logistic import (SEP_COMPLETE, SEP_CONSTANT, SEP_NONE, SEP_QUASI, fit_logistic,
                               separation_1d)
from analysis_data import PHIS, make_dataset, true_phi


def _expanded(x, s, m):
    xs, ys = [], []
    for xi, si, mi in zip(x, s, m):
        xs += [xi] * int(mi)
        ys += [1] * int(si) + [0] * int(mi - si)
    return np.asarray(xs, float), np.asarray(ys, float)


def test_recovers_phi5_phi95_on_synthetic_truth():
    ds, truth = make_dataset(trials=200, phi50=0.2, width=0.03, seed=11)
    f = fit_dataset(ds, n_boot=300, seed=1)
    t5, t95 = true_phi(0.05, 0.2, 0.03), true_phi(0.95, 0.2, 0.03)
    assert abs(float(f.phi5) - t5) < 0.01
    assert abs(float(f.phi95) - t95) < 0.01
    # the CI brackets the estimate and is narrow at 200 trials per φ̄ (calibration of the CI is the
    # coverage test's job: one draw may miss the truth 5 % of the time)
    for v in ("phi5", "phi95"):
        lo, est, hi = float(f[v + "_lo"]), float(f[v]), float(f[v + "_hi"])
        assert lo < est < hi and hi - lo < 0.03
    assert str(f.separation.values) == "none" and str(f.method.values) == "mle"


def test_recovery_over_many_combinations_with_ten_trials():
    # 12 combinations of a zipped axis with different truths, 10 φ̄ × 10 trials each
    n = 12
    ds, truth = make_dataset(zipped={"w_d__St": {"w_d": np.linspace(1.2, 2.6, n),
                                                 "St": np.linspace(0.05, 0.22, n)}},
                             phi50=lambda c: 0.12 + 0.05 * (c["w_d"] - 1.2), width=0.025, seed=5)
    f = fit_dataset(ds, n_boot=400, seed=2)
    t5 = true_phi(0.05, truth["phi50"], truth["width"])
    err = f.phi5.values - t5
    assert np.all(np.isfinite(err))
    assert np.sqrt(np.mean(err**2)) < 0.03          # single-combination rmse measured ≈ 0.02
    inside = (f.phi5_lo.values <= t5) & (t5 <= f.phi5_hi.values)
    assert inside.sum() >= 9
    # the zipped coordinates travel with the fits
    assert f.phi5.dims == ("w_d__St",)
    np.testing.assert_allclose(f.w_d.values, np.linspace(1.2, 2.6, n))
    np.testing.assert_allclose(f.St.values, np.linspace(0.05, 0.22, n))


def test_point_fit_agrees_with_statsmodels_logit_on_the_raw_trials():
    ds, _ = make_dataset(axes={"mu": [0.2, 1.0]}, trials=12, seed=3)
    f = fit_dataset(ds, n_boot=0)
    for i, mu in enumerate(ds.mu.values):
        sub = ds.sel(mu=mu)
        x = np.repeat(sub.phi.values[:, None], sub.sizes["trial"], 1).ravel()
        y = sub.clogged.transpose("phi", "trial").values.ravel().astype(float)
        res = sm.Logit(y, sm.add_constant(x)).fit(disp=0)
        np.testing.assert_allclose([f.beta0.values[i], f.beta1.values[i]], res.params, rtol=1e-6)
        b0, b1 = res.params
        np.testing.assert_allclose(f.phi5.values[i], (np.log(0.05 / 0.95) - b0) / b1, rtol=1e-6)


def test_vectorised_newton_mle_matches_statsmodels_glm():
    rng = np.random.default_rng(0)
    x = PHIS
    P = 1 / (1 + np.exp(-(x - 0.2) / 0.03))
    X = np.column_stack([np.ones_like(x), x])
    S = rng.binomial(10, P, size=(30, x.size)).astype(float)
    M = np.full_like(S, 10.0)
    sep = separation_1d(x, S, M)
    b, conv, _ = fit_logistic(X, S, M, method="mle")
    for i in np.flatnonzero(sep == SEP_NONE):
        ref = sm.GLM(np.column_stack([S[i], M[i] - S[i]]), X, family=sm.families.Binomial()).fit()
        np.testing.assert_allclose(b[i], ref.params, rtol=1e-6, atol=1e-8)
        assert conv[i]


def _firth_reference(x, y):
    """Independent Firth: maximise l + 0.5 log det(X'WX) on the expanded 0/1 rows with scipy."""
    X = np.column_stack([np.ones_like(x), (x - x.mean()) / x.std()])

    def neg(b):
        eta = X @ b
        p = 1 / (1 + np.exp(-eta))
        ll = np.sum(y * eta - np.logaddexp(0, eta))
        info = X.T @ (X * (p * (1 - p))[:, None])
        return -(ll + 0.5 * np.linalg.slogdet(info)[1])

    r = scipy.optimize.minimize(neg, np.zeros(2), method="Nelder-Mead",
                                options={"xatol": 1e-10, "fatol": 1e-12, "maxiter": 20000})
    b = r.x
    return np.array([b[0] - b[1] * x.mean() / x.std(), b[1] / x.std()])


@pytest.mark.parametrize("s", [
    [0, 0, 0, 0, 0, 10, 10, 10, 10, 10],          # complete separation
    [0, 0, 0, 0, 3, 10, 10, 10, 10, 10],          # quasi-complete (tie at one φ̄)
    [0, 0, 1, 0, 3, 5, 9, 10, 10, 10],            # overlap
])
def test_firth_matches_independent_penalised_likelihood(s):
    s = np.asarray(s, float)
    m = np.full(10, 10.0)
    X = np.column_stack([np.ones(10), PHIS])
    b, conv, _ = fit_logistic(X, s, m, method="firth")
    assert conv[0] and np.all(np.isfinite(b))
    ref = _firth_reference(*_expanded(PHIS, s, m))
    np.testing.assert_allclose(b[0], ref, rtol=1e-4)


def test_separation_classification():
    m = np.full(10, 10.0)
    cases = {SEP_COMPLETE: [0] * 5 + [10] * 5, SEP_QUASI: [0] * 4 + [4] + [10] * 5,
             SEP_NONE: [0, 0, 1, 0, 3, 5, 9, 10, 10, 10], SEP_CONSTANT: [0] * 10}
    for code, s in cases.items():
        assert separation_1d(PHIS, np.asarray(s, float), m)[0] == code
    # decreasing separation is separation too
    assert separation_1d(PHIS, np.asarray([10] * 5 + [0] * 5, float), m)[0] == SEP_COMPLETE
    assert separation_1d(PHIS, np.full(10, 10.0), m)[0] == SEP_CONSTANT


def test_separated_no_clog_all_clogged_are_flagged_finite_and_documented():
    ds, _ = make_dataset(axes={"w_d": [1.8, 2.4, 3.0, 3.5]}, seed=4,
                         overrides={(0,): "separated", (1,): "no_clog", (2,): "all_clogged"})
    with warnings.catch_warnings():
        warnings.simplefilter("error")          # no statsmodels separation warnings leak out
        f = fit_dataset(ds, n_boot=300, seed=0)
    sep, cen, meth = f.separation.values, f.censored.values, f.method.values
    phimax, phimin = PHIS.max(), PHIS.min()
    # separated → Firth: finite values inside the gap the data show, flagged
    assert sep[0] == "complete" and meth[0] == "firth" and cen[0] == "none"
    for v in ("phi5", "phi95", "phi5_lo", "phi5_hi", "phi95_lo", "phi95_hi", "beta0", "beta1"):
        assert np.isfinite(f[v].values[0]), v
    gap_lo, gap_hi = f.separation_gap_lo.values[0], f.separation_gap_hi.values[0]
    assert gap_lo == PHIS[4] and gap_hi == PHIS[5]
    assert phimin < f.phi5.values[0] < f.phi95.values[0] < phimax
    # no clog: no point value, CI is the open bound (max tested, inf)
    assert cen[1] == "no_clog" and sep[1] == "constant-outcome" and meth[1] == "none"
    assert np.isnan(f.phi5.values[1]) and np.isnan(f.phi95.values[1])
    assert f.phi5_lo.values[1] == phimax and f.phi95_lo.values[1] == phimax
    assert np.isposinf(f.phi5_hi.values[1])
    # all clogged: CI is (-inf, min tested)
    assert cen[2] == "all_clogged"
    assert np.isnan(f.phi95.values[2]) and f.phi95_hi.values[2] == phimin
    assert np.isneginf(f.phi95_lo.values[2])
    # the ordinary combination is untouched
    assert cen[3] == "none" and sep[3] == "none" and meth[3] == "mle"
    # documented: every flag variable has a long_name naming its values
    assert "no_clog" in f.censored.attrs["long_name"]
    assert "quasi-complete" in f.separation.attrs["long_name"]
    assert "firth" in f.method.attrs["long_name"]
    assert "no_clog" in f.attrs["flags_doc"]


def test_failed_and_pending_trials_are_excluded_and_counted():
    ds, _ = make_dataset(axes={"mu": [1.0]}, fail_prob=0.15, pending_prob=0.05, seed=8)
    f = fit_dataset(ds, n_boot=200, seed=0)
    st = ds.status.values
    assert int(f.n_failed.values[0]) == int((st == "failed").sum()) > 0
    assert int(f.n_pending.values[0]) == int((st == "pending").sum()) > 0
    assert int(f.n_trials.values[0]) == int((st == "done").sum())
    # mark the excluded trials as clogged: the fit must not change (status decides)
    ds2 = ds.copy(deep=True)
    ds2["clogged"] = ds2.clogged | (ds2.status != "done")
    f2 = fit_dataset(ds2, n_boot=200, seed=0)
    for v in ("beta0", "beta1", "phi5", "phi5_lo", "phi95_hi"):
        np.testing.assert_array_equal(f[v].values, f2[v].values)


def test_dimension_order_does_not_matter_and_seed_reproduces():
    a, _ = make_dataset(axes={"mu": [0.6, 1.0]}, seed=2)
    b = a.transpose("trial", "phi", "sample", "mu")
    fa, fb = fit_dataset(a, n_boot=200, seed=9), fit_dataset(b, n_boot=200, seed=9)
    for v in ("phi5", "phi5_lo", "phi95_hi"):
        np.testing.assert_array_equal(fa[v].values, fb[v].values)
    fc = fit_dataset(a, n_boot=200, seed=10)
    assert not np.array_equal(fa.phi5_lo.values, fc.phi5_lo.values)
    np.testing.assert_array_equal(fa.phi5.values, fc.phi5.values)


def test_output_contract_attrs_netcdf_and_csv(tmp_path):
    ds, _ = make_dataset(axes={"mu": [1.0]}, zipped={"w_d__St": {"w_d": [1.8, 2.4], "St": [0.1, 0.2]}},
                         seed=1, overrides={(0, 1): "no_clog"})
    f = fit_dataset(ds, probabilities=(0.05, 0.5, 0.95), n_boot=100)
    for v in ("phi5", "phi95", "phi5_lo", "phi5_hi", "phi95_lo", "phi95_hi", "beta0", "beta1",
              "separation", "censored", "n_trials", "n_failed", "phi50"):
        assert v in f, v
        assert f[v].dims == ("mu", "w_d__St")
        assert "long_name" in f[v].attrs and "units" in f[v].attrs
    for k in ("synthetic", "fidelity", "campaign_hash", "model", "stop_D"):
        assert f.attrs[k] == ds.attrs[k]
    f.to_netcdf(tmp_path / "fits.nc")
    back = xr.open_dataset(tmp_path / "fits.nc")
    np.testing.assert_array_equal(back.phi5.values, f.phi5.values)
    assert back.censored.values[0, 1] == "no_clog"
    df = fits_to_frame(f)
    df.to_csv(tmp_path / "fits.csv", index=False)
    assert len(df) == 2 and {"phi5", "w_d", "St", "mu", "censored"} <= set(df.columns)
    assert prob_name(0.025) == "phi2_5" and prob_name(0.5) == "phi50"


def test_bootstrap_1000_resamples_of_10x10_in_well_under_a_second_or_two():
    rng = np.random.default_rng(0)
    P = 1 / (1 + np.exp(-(PHIS - 0.2) / 0.03))
    s = rng.binomial(10, P).astype(float)
    m = np.full(10, 10.0)
    bootstrap_phi(PHIS, s, m, [0.05], n_boot=10, seed=0)      # warm-up
    t = time.perf_counter()
    out = bootstrap_phi(PHIS, s, m, [0.05, 0.95], n_boot=1000, seed=0, return_samples=True)
    dt = time.perf_counter() - t
    assert dt < 2.0, dt
    assert out["samples"].shape == (1000, 2) and out["frac_failed"] == 0.0
    again = bootstrap_phi(PHIS, s, m, [0.05, 0.95], n_boot=1000, seed=0)
    np.testing.assert_array_equal(out["lo"], again["lo"])


def test_phi_achieved_covariate():
    ds, _ = make_dataset(trials=60, seed=12)
    f = fit_dataset(ds, n_boot=100, covariate="phi_achieved")
    assert abs(float(f.phi5) - true_phi(0.05, 0.2, 0.03)) < 0.02
    assert f.attrs["analysis_covariate"] == "phi_achieved"


@pytest.mark.slow
def test_bootstrap_coverage_of_true_phi5_over_200_campaigns():
    """Appendix resampling, 10 φ̄ × 10 trials, 1000 resamples, default (BCa) 95 % CI: covers the
    true φ̄5 in 90–98 % of campaigns (measured 92.5 %; the plain percentile interval gave 87.5 % on
    these same campaigns, which is why BCa is the default)."""
    phi50, width = 0.2, 0.03
    P = 1 / (1 + np.exp(-(PHIS - phi50) / width))
    truth = np.array([true_phi(0.05, phi50, width), true_phi(0.95, phi50, width)])
    rng = np.random.default_rng(2026)
    hits = np.zeros(2)
    R = 200
    for r in range(R):
        s = rng.binomial(10, P).astype(float)
        o = fit_combination(PHIS, s, np.full(PHIS.size, 10.0), (0.05, 0.95), n_boot=1000,
                            seed=[1, r])
        hits += (o["lo"] <= truth) & (truth <= o["hi"])
    cover = hits / R
    print(f"coverage of true phi5, phi95: {cover}")
    assert 0.90 <= cover[0] <= 0.98, cover
    assert 0.90 <= cover[1] <= 0.98, cover


from hypothesis import example, given, settings, strategies as st  # noqa: E402


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 8).flatmap(lambda n: st.tuples(
    st.lists(st.integers(1, 6), min_size=n, max_size=n),
    st.lists(st.floats(0, 1), min_size=n, max_size=n))))
@example(([2, 2], [0.5, 0.5]))   # β1 = 0 exactly: BCa undefined, percentile interval used
def test_any_outcome_pattern_gives_a_labelled_result(data):
    m_list, frac = data
    m = np.asarray(m_list, float)
    s = np.floor(np.asarray(frac) * (m + 1)).clip(0, m)
    x = np.round(np.linspace(0.05, 0.35, m.size), 4)
    o = fit_combination(x, s, m, (0.05, 0.95), n_boot=40, seed=0)
    assert o["censored"] in ("none", "no_clog", "all_clogged", "one_phi")
    if o["censored"] == "none":
        assert o["method"] in ("mle", "firth")
        assert np.isfinite(o["beta1"])
        assert np.all(np.isfinite(o["phiP"])) == (o["beta1"] != 0)    # β1 = 0: no φ̄ trend
        assert (o["method"] == "firth") == (o["separation"] != "none")
        ok = np.isfinite(o["lo"]) & np.isfinite(o["hi"])
        assert np.all(o["lo"][ok] <= o["hi"][ok])
        assert not np.any(np.isnan(o["lo"])) and not np.any(np.isnan(o["hi"]))
    elif o["censored"] == "no_clog":
        assert s.sum() == 0 and np.all(np.isnan(o["phiP"])) and np.all(o["lo"] == x.max())
    elif o["censored"] == "all_clogged":
        assert np.all(s == m) and np.all(o["hi"] == x.min())
    else:
        assert m.size == 1 and np.all(np.isnan(o["phiP"]))


def test_ci_band_over_p_reproduces_the_fitted_phi5_phi95_intervals():
    """Figure 22's band is the same resamples as fit_dataset's CIs: at P = 0.05/0.95 they agree."""
    ds, _ = make_dataset(axes={"mu": [0.6, 1.0]}, seed=6)
    f = fit_dataset(ds, n_boot=300, seed=4)
    for i in range(2):
        sub = ds.isel(mu=i)
        from analysis.fit import grouped
        x, s, m = grouped(ds.phi.values, sub.clogged.transpose("phi", "trial").values,
                          (sub.status == "done").transpose("phi", "trial").values)
        band = bootstrap_phi(x, s, m, [0.05, 0.5, 0.95], n_boot=300,
                             seed=np.random.default_rng([4, i]), ci="bca")
        np.testing.assert_allclose(band["lo"][[0, 2]], [f.phi5_lo.values[i], f.phi95_lo.values[i]])
        np.testing.assert_allclose(band["hi"][[0, 2]], [f.phi5_hi.values[i], f.phi95_hi.values[i]])
