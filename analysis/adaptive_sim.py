"""Simulated campaigns of one combination with a known logistic truth: the paper's grid design
against the adaptive design (:mod:`analysis.design`), in-process with Bernoulli draws.

Truth: P(φ̄) = 1/(1 + exp(−(φ̄ − φ̄50)/s)). Every simulated campaign is fitted and bootstrapped
exactly as :func:`analysis.fit.fit_combination` does for a dataset (same estimator, BCa interval).

* **Grid** (the paper's rule): ``n_points`` φ̄ values equally spaced, snapped to the allowed
  φ̄ values, between the largest allowed φ̄ with P ≤ 0.01 and the smallest with P ≥ 0.99 (where
  a pilot would see P = 0 and P = 1 with 10 trials), each run ``trials_per_phi`` times. The grid
  is told where the transition lies; the adaptive design is not.
* **Adaptive**: rounds of ``batch`` trials from the allowed φ̄ values chosen by
  :func:`analysis.design.next_phis`, starting from nothing.

Widths are of the 95 % CIs clipped to the physical φ̄ range [0, 0.36] (as :mod:`analysis.power`);
coverage is the share of intervals that hold the true φ̄5 / φ̄95.
"""
from __future__ import annotations

import numpy as np

from .design import next_phis
from .fit import fit_combination
from .phi_range import PHI_PHYSICAL

__all__ = ["truth_quantiles", "paper_grid", "adaptive_run", "summarise", "ci_record"]

PROBS = (0.05, 0.95)


def prob(phi, phi50: float, width: float):
    return 1.0 / (1.0 + np.exp(-(np.asarray(phi, float) - phi50) / width))


def truth_quantiles(phi50: float, width: float) -> np.ndarray:
    """True (φ̄5, φ̄95)."""
    p = np.asarray(PROBS)
    return phi50 + width * np.log(p / (1 - p))


def paper_grid(phi50: float, width: float, allowed, n_points: int) -> np.ndarray:
    """The paper's grid: ``n_points`` allowed φ̄ equally spaced from the largest with P ≤ 0.01 to
    the smallest with P ≥ 0.99 (the allowed ends where P never gets there)."""
    allowed = np.sort(np.asarray(allowed, float))
    P = prob(allowed, phi50, width)
    lo = allowed[P <= 0.01].max() if (P <= 0.01).any() else allowed[0]
    hi = allowed[P >= 0.99].min() if (P >= 0.99).any() else allowed[-1]
    want = np.linspace(lo, hi, n_points)
    idx = np.abs(allowed[None, :] - want[:, None]).argmin(1)
    return np.unique(allowed[idx])


def _grouped(x, y):
    u, inv = np.unique(np.asarray(x, float), return_inverse=True)
    s = np.bincount(inv, weights=np.asarray(y, float), minlength=u.size)
    m = np.bincount(inv, minlength=u.size).astype(float)
    return u, s, m


def ci_record(x, y, truth, n_boot: int, seed) -> dict:
    """Fit the trials (φ̄ ``x``, outcome ``y``): clipped CI widths, coverage, open ends."""
    u, s, m = _grouped(x, y)
    o = fit_combination(u, s, m, PROBS, n_boot=n_boot, seed=seed, ci="bca")
    lo, hi = np.asarray(o["lo"], float), np.asarray(o["hi"], float)
    has = ~(np.isnan(lo) | np.isnan(hi))
    width = np.where(has, np.clip(hi, *PHI_PHYSICAL) - np.clip(lo, *PHI_PHYSICAL), np.nan)
    with np.errstate(invalid="ignore"):
        covered = (lo <= truth) & (truth <= hi)
    return {"width": width, "covered": covered, "n": int(m.sum())}


def adaptive_run(phi50: float, width: float, allowed, budget: int, batch: int, rng,
                 checkpoints=()) -> tuple[np.ndarray, np.ndarray, dict]:
    """One adaptive campaign: returns (φ̄, outcome) of all trials and {n: (φ̄, outcome)} at
    every checkpoint trial count reached at the end of a round."""
    x = np.zeros(0)
    y = np.zeros(0, bool)
    snaps = {}
    allowed = np.asarray(allowed, float)
    while x.size < budget:
        phis, _ = next_phis(allowed, x, y, min(batch, budget - x.size))
        x = np.concatenate([x, phis])
        y = np.concatenate([y, rng.random(phis.size) < prob(phis, phi50, width)])
        if x.size in checkpoints:
            snaps[x.size] = (x.copy(), y.copy())
    return x, y, snaps


def summarise(records: list[dict]) -> dict:
    """Median clipped widths and coverage of a list of :func:`ci_record` results."""
    w = np.array([r["width"] for r in records], float)
    c = np.array([r["covered"] for r in records], bool)
    return {"phi5_width": float(np.nanmedian(w[:, 0])), "phi95_width": float(np.nanmedian(w[:, 1])),
            "phi5_coverage": float(c[:, 0].mean()), "phi95_coverage": float(c[:, 1].mean()),
            "n_rep": len(records)}


def compare(phi50: float, width: float, allowed, budget: int, batch: int, n_rep: int = 200,
            n_boot: int = 200, seed: int = 0, trials_per_phi: int = 10) -> dict:
    """Grid (``budget // trials_per_phi`` φ̄ × ``trials_per_phi``) and adaptive (``budget`` in
    rounds of ``batch``) at the same trial count: {"grid": summary, "adaptive": summary,
    "grid_phis": [...]}."""
    truth = truth_quantiles(phi50, width)
    n_points = max(2, budget // trials_per_phi)
    grid = paper_grid(phi50, width, allowed, n_points)
    g, a = [], []
    for r in range(n_rep):
        rng = np.random.default_rng([seed, r])
        gx = np.repeat(grid, trials_per_phi)
        gy = rng.random(gx.size) < prob(gx, phi50, width)
        g.append(ci_record(gx, gy, truth, n_boot, np.random.default_rng([seed, r, 1])))
        ax, ay, _ = adaptive_run(phi50, width, allowed, gx.size, batch, rng)
        a.append(ci_record(ax, ay, truth, n_boot, np.random.default_rng([seed, r, 2])))
    return {"grid": summarise(g), "adaptive": summarise(a), "grid_phis": [float(p) for p in grid],
            "n_trials": int(grid.size * trials_per_phi), "truth": truth}
