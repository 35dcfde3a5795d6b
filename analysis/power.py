"""Planning: expected CI width of φ̄5/φ̄95 against trials per φ̄, before any simulation (Appendix).

For a guessed ``synthetic-logistic`` truth P = 1/(1 + exp(−(φ̄ − φ̄50)/s)) (``width`` = s) and the
planned φ̄ values, ``n_rep`` campaigns are simulated for each number of trials per φ̄, each is fitted
and bootstrapped exactly as :func:`analysis.fit.fit_dataset` does (same estimator, same interval),
and the table reports the median and mean CI width of φ̄5 and φ̄95, how often the interval covered
the truth, the rms error of the point value, and how often the campaign was separated or had no
finite CI — the Appendix's N_t = 10, 20, 40 question answered before running anything.

An interval is *open-ended* when an end lies at ±∞ or beyond the physical φ̄ range [0, 0.36]
(:mod:`analysis.phi_range`; e.g. 7.9e14 from an almost flat resample): it says "no bound inside
the physical range", not "a wide interval". Widths are taken of the intervals clipped to
[0, 0.36] (so an open-ended one counts as reaching the bound, never as 1e15), and the share of
open-ended intervals is ``frac_unbounded_ci`` (either φ̄_P) and ``phi5_frac_unbounded``,
``phi95_frac_unbounded``. Point values are censored at the physical bounds before the rms
error. ``true_phi5_flag``/``true_phi95_flag`` say whether the true value lies inside the planned
φ̄ values (``tested``), outside them (``extrapolated``) or beyond [0, 0.36] (``censored``: no
campaign can measure it).
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from .fit import fit_combination
from .phi_range import PHI_PHYSICAL, censor, phi_flags

__all__ = ["power_table"]


def power_table(phi50: float, width: float, phis: list[float], trials_per_phi: list[int],
                n_rep: int = 200, n_boot: int = 200, seed: int = 0, ci: str = "bca") -> pd.DataFrame:
    """One row per entry of ``trials_per_phi``; columns described in the module docstring.

    Columns: ``trials_per_phi``, ``n_trials``, ``true_phi5``, ``true_phi95``, ``true_phi5_flag``,
    ``true_phi95_flag``,
    ``phi5_ci_width_median``, ``phi5_ci_width_mean``, ``phi95_ci_width_median``,
    ``phi95_ci_width_mean``, ``phi5_coverage``, ``phi95_coverage``, ``phi5_rmse``,
    ``phi95_rmse``, ``frac_separated``, ``frac_censored``, ``frac_unbounded_ci``, ``n_rep``,
    ``n_boot``. Widths are of the intervals clipped to [0, 0.36];
    ``frac_unbounded_ci``: the share of replicates with an open-ended φ̄5 or φ̄95 interval;
    ``phi5_frac_unbounded``, ``phi95_frac_unbounded``: the same per φ̄_P.
    """
    if width <= 0:
        raise ValueError("width must be positive")
    phis = np.asarray(sorted(float(p) for p in phis))
    if phis.size < 2:
        raise ValueError("need at least two φ̄ values")
    P = 1.0 / (1.0 + np.exp(-(phis - phi50) / width))
    truth = phi50 + width * np.log(np.array([0.05, 0.95]) / np.array([0.95, 0.05]))
    tflags = phi_flags(truth, phis.min(), phis.max())
    rows = []
    for k, nt in enumerate(trials_per_phi):
        nt = int(nt)
        rng = np.random.default_rng([int(seed), k, nt])
        wid = np.full((n_rep, 2), np.nan)
        cov = np.zeros((n_rep, 2), bool)
        err = np.full((n_rep, 2), np.nan)
        sep = cen = unb = 0
        unb_p = np.zeros(2, int)
        m = np.full(phis.size, float(nt))
        for r in range(n_rep):
            s = rng.binomial(nt, P).astype(float)
            o = fit_combination(phis, s, m, (0.05, 0.95), n_boot=n_boot,
                                seed=np.random.default_rng([int(seed), k, nt, r]), ci=ci)
            sep += o["separation"] in ("complete", "quasi-complete")
            cen += o["censored"] != "none"
            lo, hi = np.asarray(o["lo"]), np.asarray(o["hi"])
            with np.errstate(invalid="ignore"):
                fin = (np.isfinite(lo) & np.isfinite(hi) & (lo >= PHI_PHYSICAL[0])
                       & (hi <= PHI_PHYSICAL[1]))
            has = ~(np.isnan(lo) | np.isnan(hi))
            unb += bool(not fin.all())
            unb_p += ~fin
            wid[r] = np.where(has, np.clip(hi, *PHI_PHYSICAL) - np.clip(lo, *PHI_PHYSICAL), np.nan)
            cov[r] = (lo <= truth) & (truth <= hi)
            err[r] = censor(np.asarray(o["phiP"])) - censor(truth)
        with np.errstate(invalid="ignore"):
            rows.append({
                "trials_per_phi": nt, "n_trials": nt * phis.size,
                "true_phi5": truth[0], "true_phi95": truth[1],
                "true_phi5_flag": str(tflags[0]), "true_phi95_flag": str(tflags[1]),
                "phi5_ci_width_median": np.nanmedian(wid[:, 0]),
                "phi5_ci_width_mean": np.nanmean(wid[:, 0]),
                "phi95_ci_width_median": np.nanmedian(wid[:, 1]),
                "phi95_ci_width_mean": np.nanmean(wid[:, 1]),
                "phi5_coverage": cov[:, 0].mean(), "phi95_coverage": cov[:, 1].mean(),
                "phi5_rmse": np.sqrt(np.nanmean(err[:, 0] ** 2)),
                "phi95_rmse": np.sqrt(np.nanmean(err[:, 1] ** 2)),
                "frac_separated": sep / n_rep, "frac_censored": cen / n_rep,
                "frac_unbounded_ci": unb / n_rep, "phi5_frac_unbounded": unb_p[0] / n_rep,
                "phi95_frac_unbounded": unb_p[1] / n_rep, "n_rep": n_rep, "n_boot": n_boot,
            })
    df = pd.DataFrame(rows)
    df.attrs.update({"synthetic": "yes", "phi50": phi50, "width": width,
                     "phis": ",".join(f"{p:g}" for p in phis), "ci": ci,
                     "note": "synthetic-logistic planning estimate; no simulation was run"})
    return df
