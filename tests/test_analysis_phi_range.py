"""Impossible φ̄ values are labelled, censored at the physical bounds and never plotted as measured."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402
import xarray as xr  # noqa: E402

from analysis import plots  # noqa: E402
from analysis.fit import fit_dataset, fits_to_frame  # noqa: E402
from analysis.phi_range import PHI_PHYSICAL, censor, phi_flags, phi_text  # noqa: E402
from analysis.report import write_report  # noqa: E402
from analysis_data import make_dataset  # noqa: E402
from clogcampaign.collect import write_dataset  # noqa: E402
from clogcampaign.spec import AXIS_RANGES  # noqa: E402

PHI_VARS = [f"phi{p}{e}" for p in (5, 95) for e in ("", "_lo", "_hi")]
P50 = {1.2: 0.1, 1.8: 0.25, 2.4: 0.35}


def test_the_physical_range_is_the_campaigns_phi_range():
    assert PHI_PHYSICAL == AXIS_RANGES["phi"][:2]


def test_flags_censor_and_text():
    v = np.array([0.15, 0.05, 0.3, -0.06, 7.9e14, -np.inf, np.inf, np.nan])
    assert list(phi_flags(v, 0.1, 0.2)) == ["tested", "extrapolated", "extrapolated", "censored",
                                            "censored", "unbounded", "unbounded", "none"]
    c = censor(v)
    assert c[3] == 0.0 and c[4] == 0.36 and np.isneginf(c[5]) and np.isnan(c[7])
    assert phi_text(0.0, "censored", -0.06) == "≤ 0 (censored)"
    assert phi_text(0.36, "censored", 7.9e14) == "≥ 0.36 (censored)"
    assert phi_text(np.inf, "unbounded") == "+∞ (unbounded)"
    assert phi_text(0.05, "extrapolated") == "0.05 (extrapolated)"


@pytest.fixture(scope="module")
def wide():
    """φ̄5 below 0 at w/d 1.2, φ̄95 above 0.36 at w/d 1.8 and 2.4: a wide transition at few φ̄."""
    ds, _ = make_dataset(axes={"w_d": [1.2, 1.8, 2.4]}, phis=np.linspace(0.1, 0.3, 5), trials=20,
                         phi50=lambda c: P50[c["w_d"]], width=0.05, seed=1)
    return ds, fit_dataset(ds, n_boot=200, seed=0)


def test_estimates_and_ci_ends_beyond_the_physical_range_are_censored_and_labelled(wide, tmp_path):
    ds, f = wide
    assert float(f.phi5_unclipped[0]) < 0 and str(f.phi5_flag[0].values) == "censored"
    assert float(f.phi5[0]) == 0.0
    assert float(f.phi95_unclipped[2]) > 0.36 and float(f.phi95[2]) == 0.36
    for v in PHI_VARS:
        val = f[v].values
        fin = np.isfinite(val)
        assert np.all((val[fin] >= 0) & (val[fin] <= 0.36)), v
        flags = f[v + "_flag"].values.astype(str)
        raw = f[v + "_unclipped"].values
        assert np.all((flags == "censored") == (np.isfinite(raw) & ((raw < 0) | (raw > 0.36)))), v
        assert set(flags) <= {"tested", "extrapolated", "censored", "unbounded", "none"}
    assert "extrapolated" in set(f.phi5_lo_flag.values.astype(str))
    # the flags travel to fits.nc and fits.csv
    write_dataset(f, tmp_path / "fits.nc")
    back = xr.load_dataset(tmp_path / "fits.nc")
    assert list(back.phi5_flag.values.astype(str)) == list(f.phi5_flag.values.astype(str))
    fits_to_frame(f).to_csv(tmp_path / "fits.csv", index=False)
    csv = pd.read_csv(tmp_path / "fits.csv")
    assert "phi95_hi_flag" in csv.columns and "Unnamed: 0" not in csv.columns
    for v in PHI_VARS:
        fin = np.isfinite(csv[v])
        assert csv[v][fin].between(0, 0.36).all(), v


def test_tiny_separated_campaign_has_unbounded_ends_not_numbers(tmp_path):
    ds, _ = make_dataset(phis=[0.1, 0.2], trials=2, overrides={(): "separated"}, seed=1)
    f = fit_dataset(ds, n_boot=200)
    for v in ("phi5_lo", "phi5_hi", "phi95_lo", "phi95_hi"):
        assert str(f[v + "_flag"].values) in ("unbounded", "censored"), v
    html = write_report(ds, f, tmp_path / "r", survival=False).read_text()
    assert "(unbounded)" in html


def test_report_table_writes_labels_not_impossible_numbers(wide, tmp_path):
    ds, f = wide
    html = write_report(ds, f, tmp_path / "r", survival=False, max_combos=1).read_text()
    table = html[html.index("Fits per combination"):html.index("Multi-parameter")]
    assert "≤ 0 (censored)" in table and "≥ 0.36 (censored)" in table
    assert "(extrapolated)" in table
    assert "-0.0258" not in table and "0.385" not in table and "e+1" not in table


def _legend(ax):
    leg = ax.get_legend()
    return [t.get_text() for t in leg.get_texts()] if leg else []


def test_figures_keep_to_the_physical_range_and_mark_what_is_not_measured(wide):
    ds, f = wide
    fig = plots.phi_vs_axis_figure(f, "w_d")
    ax = fig.axes[0]
    lo, hi = ax.get_ylim()
    assert lo >= -0.02 and hi <= 0.36 * 1.06
    assert any("censored" in t for t in _legend(ax))
    # the measured φ̄5 series holds only the tested values (not the censored 0 at w/d 1.2)
    series = [c for c in ax.containers if c.get_label() == "φ̄₅"]
    assert series and list(series[0].lines[0].get_xdata()) == [1.8, 2.4]
    for k in range(3):
        fig = plots.ci_band_figure(ds, f, {"w_d": k})
        lo, hi = fig.axes[0].get_xlim()
        assert -0.02 <= lo <= 0.0 and 0.36 <= hi <= 0.38, (k, lo, hi)
        fig = plots.probability_figure(ds, f, {"w_d": k})
        lo, hi = fig.axes[0].get_xlim()
        assert -0.02 <= lo <= 0.0 and 0.36 <= hi <= 0.38, (k, lo, hi)
    fig = plots.ci_band_figure(ds, f, {"w_d": 0})
    txt = " ".join(t.get_text() for t in fig.axes[0].texts)
    assert "censored" in txt
    # the wide transition's CI band runs past the physical range: it is marked where it is cut
    assert any("CI cut at the axis" in t for t in _legend(fig.axes[0]))
    fig = plots.regime_map_figure(f, "w_d", "w_d", var="phi95")
    assert any("censored" in t for t in _legend(fig.axes[0]))
    plt.close("all")
