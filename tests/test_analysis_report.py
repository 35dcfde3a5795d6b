"""Report and figures: every figure is made, tagged, and the HTML is self-contained."""
import re
import sys

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

from analysis import plots  # noqa: E402
from analysis.fit import fit_dataset  # noqa: E402
from analysis.report import derived_table, write_report  # noqa: E402
from analysis_data import make_dataset  # noqa: E402


@pytest.fixture(scope="module")
def campaign():
    ds, _ = make_dataset(axes={"mu": [0.2, 1.0]},
                         zipped={"w_d__St": {"w_d": [1.8, 2.4, 3.0], "St": [0.1, 0.19, 0.3]}},
                         phi50=lambda c: 0.12 + 0.03 * c["w_d"] - 0.02 * c["mu"], fail_prob=0.05,
                         overrides={(0, 2): "no_clog", (1, 2): "all_clogged", (1, 1): "separated"},
                         seed=3)
    return ds, fit_dataset(ds, n_boot=200, seed=0)


def _titles(fig):
    out = [fig._suptitle.get_text()] if fig._suptitle is not None else []
    return out + [a.get_title() for a in fig.axes]


def test_report_makes_every_figure_png_pdf_and_inline_html(campaign, tmp_path):
    ds, fits = campaign
    path = write_report(ds, fits, tmp_path / "rep", max_combos=2)
    assert path == tmp_path / "rep" / "index.html"
    names = {p.name for p in (tmp_path / "rep").iterdir()}
    stems = ["fig12_probability_0", "fig22_ci_band_0", "fig13_phi_vs_w_d", "fig13_phi_vs_St",
             "fig13_phi_vs_mu", "regime_map", "fig8_9_timeseries", "fig2_dlvo", "survival_0"]
    for stem in stems:
        assert f"{stem}.png" in names and f"{stem}.pdf" in names, stem
        assert (tmp_path / "rep" / f"{stem}.png").stat().st_size > 5000
    text = path.read_text(encoding="utf-8")
    n_png = len([n for n in names if n.endswith(".png")])
    assert text.count("src='data:image/png;base64,") == n_png
    # no external resource of any kind: no http(s) / protocol-relative src or href, no <link>/<script>
    assert not re.search(r"""(src|href)\s*=\s*['"]?\s*(https?:)?//""", text, re.I)
    assert "<link" not in text.lower() and "<script" not in text.lower()
    assert "url(" not in text.lower()
    assert "SYNTHETIC DATA" in text
    assert "Derived parameters" in text and "derived_tau" in text
    assert "no_clog" in text and "all_clogged" in text and "firth" in text
    assert "Multi-parameter log-odds fit (4.1)" in text and "Constant-hazard check" in text


def test_every_figure_title_says_synthetic_and_reduced_fidelity(campaign):
    ds, fits = campaign
    figs = [plots.probability_figure(ds, fits, {"mu": 0, "w_d__St": 0}),
            plots.ci_band_figure(ds, fits, {"mu": 0, "w_d__St": 0}),
            plots.phi_vs_axis_figure(fits, "w_d"), plots.regime_map_figure(fits, "mu", "w_d"),
            plots.timeseries_figure(ds), plots.dlvo_figure(ds)]
    from analysis.survival import fit_survival
    figs.append(plots.survival_figure(ds, fit_survival(ds), {"mu": 1, "w_d__St": 0}))
    for fig in figs:
        assert any("SYNTHETIC" in t for t in _titles(fig)), _titles(fig)
    real = ds.copy()
    real.attrs.update(synthetic="no", fidelity="screening")
    rf = fits.copy()
    rf.attrs.update(synthetic="no", fidelity="screening")
    for fig in (plots.probability_figure(real, rf, {"mu": 1, "w_d__St": 0}),
                plots.phi_vs_axis_figure(rf, "St"), plots.timeseries_figure(real)):
        t = " ".join(_titles(fig))
        assert "fidelity: screening (not paper)" in t and "SYNTHETIC" not in t
    real.attrs.update(fidelity="paper")
    assert plots.provenance_tag(real.attrs) == ""
    plt_close()


def plt_close():
    import matplotlib.pyplot as plt
    plt.close("all")


def test_phi_vs_axis_draws_shading_errorbars_and_censored_markers(campaign):
    ds, fits = campaign
    fig = plots.phi_vs_axis_figure(fits, "w_d")
    ax = fig.axes[0]
    assert len(ax.collections) >= 4                          # light + dark band per series, bars
    labels = ax.get_legend_handles_labels()[1]
    assert any("no clog" in lab for lab in labels) and any("clogged at every" in lab for lab in labels)
    plt_close()


def test_dlvo_figure_uses_solver_and_degrades_without_it(campaign, monkeypatch):
    ds, _ = campaign
    dlvo = pytest.importorskip("solver.dlvo")
    fig = plots.dlvo_figure(ds)
    # close-range pair panel: the curve minimum is the table-1 maximum adhesion force
    ax = fig.axes[0]
    ymin = min(np.min(l.get_ydata()) for l in ax.lines if len(l.get_ydata()) > 2)
    Fa = max(dlvo.max_adhesion_force("pair", A, 5e-6) for A in plots.TABLE1_A131)
    np.testing.assert_allclose(-ymin, Fa * 1e9, rtol=0.02)
    monkeypatch.setitem(sys.modules, "solver.dlvo", None)     # import now raises ImportError
    fig2 = plots.dlvo_figure(ds)
    texts = [t.get_text() for a in fig2.axes for t in a.texts]
    assert any("solver.dlvo not available" in t for t in texts)
    assert any("SYNTHETIC" in t for t in _titles(fig2))
    plt_close()


def test_derived_table_and_dataset_without_series(campaign, tmp_path):
    ds, fits = campaign
    df = derived_table(ds)
    assert {"derived_tau", "derived_v_mean_si", "mu", "phi"} <= set(df.columns)
    bare = ds.drop_vars([v for v in ds.data_vars if v.startswith(("ts_", "derived_"))])
    path = write_report(bare, fits, tmp_path / "bare", survival=False, max_combos=1)
    assert "no ts_* time series" not in path.read_text()      # the note is inside the PNG
    assert (tmp_path / "bare" / "fig8_9_timeseries.png").exists()


def test_report_on_a_single_combination(tmp_path):
    ds, _ = make_dataset(trials=8, seed=1)
    fits = fit_dataset(ds, n_boot=100)
    path = write_report(ds, fits, tmp_path / "one")
    assert "fig12_probability_0.png" in {p.name for p in (tmp_path / "one").iterdir()}
    assert path.exists()


def test_report_speaks_plain_text_and_does_not_dress_synthetic_data_as_simulation(tmp_path):
    ds, _ = make_dataset(axes={"mu": [0.2, 0.6, 1.0]}, trials=5, seed=2)
    ds.attrs.update(numerics_resolution=6, numerics_collision="bgk", numerics_tau=1.0,
                    numerics_precision="f64")
    fits = fit_dataset(ds, n_boot=20)
    text = write_report(ds, fits, tmp_path / "r", max_combos=3).read_text(encoding="utf-8")
    assert "``" not in text and ":func:" not in text and "*inside" not in text
    assert "numerics_resolution" not in text and "numerics_collision" not in text
    words = re.sub(r"data:image/png;base64,[^']*", "", text)
    assert "d/δx" not in words and "BGK" not in words
    assert not any("fidelity: synthetic" in t for t in _titles(plots.phi_vs_axis_figure(fits, "mu")))
    assert "Survival figures are drawn for the first 2 of the 3 combinations" in text
    fig = plots.probability_figure(ds, fits, {"mu": 0})
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert any(lab.startswith("synthetic trials") for lab in labels)
    assert not any("simulations" in lab for lab in labels)
    real = ds.copy()
    real.attrs.update(synthetic="no", fidelity="screening")
    fig = plots.probability_figure(real, fits, {"mu": 0})
    assert any("simulations" in t.get_text() for t in fig.axes[0].get_legend().get_texts())
    plt_close()


def test_report_and_readme_give_the_same_bca_coverage(campaign):
    from pathlib import Path
    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
    m = re.search(r"true φ̄5 in only ([\d.]+) % of (\d+) synthetic campaigns[^(]*\(BCa: ([\d.]+) %\)",
                  " ".join(readme.split()))
    assert m, "README's BCa coverage sentence"
    _, fits = campaign
    doc = " ".join(str(fits.attrs["flags_doc"]).split())
    pct, n, bca = m.groups()
    assert f"in {n} campaigns" in doc and f"true φ̄5 in {pct} % of campaigns, BCa in {bca} %" in doc


def test_fidelity_budget_reads_as_a_table_not_json():
    """The tier's measured budget (a JSON attribute) is shown as rows a reader can scan."""
    import json
    from analysis.report import budget_html
    entry = {"resolution": 10, "collision": "bgk", "tau": 1.0, "precision": "f64",
             "errors": {"sphere_drag": 0.12, "poiseuille": 0.00309},
             "error_units": {"sphere_drag": "relative", "poiseuille": "relative"},
             "seconds_per_step": 0.0181, "projected_trial_hours": 2.35}
    out = budget_html(json.dumps(entry))
    assert "{" not in out and "<table class='budget'>" in out
    assert "<tr><td>sphere_drag</td><td>0.12</td><td>relative</td></tr>" in out
    assert "<tr><td>projected reference trial</td><td>2.35</td><td>h</td></tr>" in out
    assert budget_html("not measured (custom numerics)") == "not measured (custom numerics)"


def test_every_figure_caption_says_what_to_look_at(campaign, tmp_path):
    """Each figure of the generated page has a caption with a sentence on what to look at."""
    import re
    ds, fits = campaign
    text = write_report(ds, fits, tmp_path / "cap", max_combos=2).read_text(encoding="utf-8")
    caps = re.findall(r"<figcaption>(.*?)</figcaption>", text, flags=re.S)
    assert len(caps) >= 9 and text.count("<figure") == len(caps)
    assert [c for c in caps if "Look " not in c] == []
