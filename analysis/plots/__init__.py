"""Figures of a campaign and its fits (paper figures 2, 8, 9, 12, 13, 15–23).

Every function returns a ``matplotlib.figure.Figure`` (Agg backend; nothing is shown) whose
title ends with the dataset's provenance tag from :func:`provenance_tag` — "SYNTHETIC data" for
``synthetic == "yes"``, "fidelity: X (not paper)" for any fidelity other than ``paper`` and
"reduced scene" for ``reduced_scene == "yes"`` — so no figure of a synthetic, cheaper-tier or
reduced-scene campaign can pass for a paper-fidelity result.

φ̄ values are drawn as estimates only where they lie inside the tested φ̄ range
(:mod:`analysis.phi_range`): extrapolated values are open markers (labelled), values beyond the
physical 0–0.36 are crosses at the bound ("censored, not an estimate"), CI bars with an open or
censored end run to the axis edge, and φ̄ axes span the physical range, never the fit's tails.

* :func:`probability_figure` — P = N_j/N_t against φ̄ with the fitted (4.1) curve, φ̄5/φ̄95 (fig. 12).
* :func:`ci_band_figure` — bootstrap 95 % CI of φ̄ over P with error bars at φ̄5/φ̄95 (fig. 22).
* :func:`phi_vs_axis_figure` — φ̄5/φ̄95 against any axis with CI error bars, light shading for
  5–95 % and dark for > 95 % (figs 13, 15–21, 23). Censored combinations are drawn as open
  triangles at the tested bound (▲ "no clog up to here", ▼ "clogged from here on").
* :func:`regime_map_figure` — φ̄5 (or any fitted variable) over two axes.
* :func:`timeseries_figure` — exit count against time and ⟨v⟩ against D̄ of chosen trials (figs 8, 9).
* :func:`survival_figure` — P for other run lengths from the exponential time-to-clog model.
* :func:`dlvo_figure` — DLVO force profiles (fig. 2) from ``solver.dlvo.force``; an explicit
  "solver.dlvo not available" panel if that import fails.
"""
import matplotlib

matplotlib.use("Agg")  # before any part imports pyplot: nothing is ever shown

from .common import (  # noqa: E402, F401
    AXIS_LABELS,
    DARK,
    LIGHT,
    axes_of,
    combo_label,
    flags_of,
    full_index,
    provenance_tag,
    titled,
)
from .phi_figures import (  # noqa: E402, F401
    ci_band_figure,
    phi_vs_axis_figure,
    probability_figure,
    regime_map_figure,
)
from .trial_figures import (  # noqa: E402, F401
    survival_figure,
    timeseries_figure,
)
from .dlvo_profiles import (  # noqa: E402, F401
    TABLE1_A131,
    TABLE1_A132,
    dlvo_figure,
)

__all__ = ["provenance_tag", "titled", "axes_of", "combo_label", "probability_figure",
           "ci_band_figure", "phi_vs_axis_figure", "regime_map_figure", "timeseries_figure",
           "dlvo_figure", "survival_figure", "full_index", "AXIS_LABELS"]
