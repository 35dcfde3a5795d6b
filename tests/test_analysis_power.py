"""clog plan --power backend: expected CI width of φ̄5/φ̄95 against trials per φ̄."""
import numpy as np
import pytest

from analysis.power import power_table


def test_power_table_width_shrinks_like_one_over_sqrt_trials():
    phis = list(np.linspace(0.06, 0.33, 10))
    df = power_table(0.2, 0.03, phis, [10, 40], n_rep=40, n_boot=150, seed=3)
    assert list(df.trials_per_phi) == [10, 40]
    np.testing.assert_allclose(df.true_phi5, 0.2 + 0.03 * np.log(0.05 / 0.95))
    w10, w40 = df.phi5_ci_width_median
    # 4× the trials → about half the width (√4); allow the Monte-Carlo noise of 40 replicates
    assert 0.35 < w40 / w10 < 0.65
    assert np.all(df.phi5_coverage > 0.8) and np.all(df.phi95_coverage > 0.8)
    assert df.attrs["synthetic"] == "yes"
    for c in ("phi95_ci_width_median", "phi5_rmse", "frac_separated", "frac_unbounded_ci"):
        assert c in df and np.all(np.isfinite(df[c]))


def test_power_table_reports_separation_for_a_steep_transition():
    # s much smaller than the φ̄ spacing: most campaigns are separated
    df = power_table(0.2, 0.002, [0.1, 0.15, 0.2, 0.25, 0.3], [5], n_rep=20, n_boot=50)
    assert df.frac_separated.iloc[0] > 0.5


def test_power_table_is_reproducible_and_validates():
    a = power_table(0.2, 0.03, [0.1, 0.2, 0.3], [8], n_rep=10, n_boot=50, seed=1)
    b = power_table(0.2, 0.03, [0.1, 0.2, 0.3], [8], n_rep=10, n_boot=50, seed=1)
    assert a.equals(b)
    with pytest.raises(ValueError):
        power_table(0.2, -1.0, [0.1, 0.2], [8])


def test_power_widths_never_count_an_open_interval_as_a_number():
    # the demo's planned φ̄ with a wide guessed transition: true φ̄95 0.397 lies beyond 0.36
    df = power_table(0.25, 0.05, [0.12, 0.24, 0.36], [3, 10], n_rep=20, n_boot=50, seed=2)
    assert list(df.true_phi95_flag) == ["censored"] * 2
    assert list(df.true_phi5_flag) == ["extrapolated"] * 2
    for c in ("phi5_ci_width_median", "phi5_ci_width_mean", "phi95_ci_width_median",
              "phi95_ci_width_mean", "phi5_rmse", "phi95_rmse"):
        assert np.all(df[c] <= 0.36), (c, df[c].tolist())
    assert np.all(df.phi95_frac_unbounded > 0.5)
    assert np.all(df.frac_unbounded_ci >= df[["phi5_frac_unbounded", "phi95_frac_unbounded"]].max(axis=1))
