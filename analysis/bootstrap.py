"""Percentile bootstrap of φ̄_P for one parameter combination (paper, Appendix).

The Appendix's method: draw a sample of the combination's trials *with replacement, of the same
size*, refit the log-odds model (4.1) and repeat; the 2.5 % and 97.5 % percentiles of φ̄ at each P
give the 95 % CI. Resampling N trials with replacement is the same, in distribution, as drawing
multinomial counts over the distinct (x, outcome) cells with probabilities = observed cell
frequencies, so the resamples are drawn as a ``(n_boot, n_cells)`` count matrix and fitted all at
once with :func:`analysis.logistic.fit_logistic` — 1000 resamples of 10 φ̄ × 10 trials take a few
hundredths of a second.

Each resample is fitted with the same rule as the point estimate (:func:`estimator`): the MLE
where it exists; Firth's penalised likelihood where the resample is (quasi-)completely
separated (or always Firth with ``method="firth"``). A resample with a constant outcome has no
fitted curve: all 0s means no clog at any tested φ̄ (every φ̄_P counted as +∞), all 1s means
every trial clogged (−∞). Percentiles are taken with the inverted-CDF (no interpolation) rule, so
an interval end is ±∞ exactly when more than 2.5 % of resamples say "beyond every tested φ̄" —
an honest open bound rather than a made-up number.

``ci="bca"`` keeps the same resamples but reads the bias-corrected and accelerated percentile
levels (Efron 1987; acceleration from a leave-one-trial-out jackknife, one refit per distinct
cell). The plain percentile interval under-covers at 10 trials per φ̄ (see analysis.fit).
"""
from __future__ import annotations

import numpy as np

from .logistic import (SEP_CONSTANT, SEP_NONE, fit_logistic, separation_1d)

__all__ = ["estimator", "bootstrap_phi", "phi_at", "logit"]


def logit(p):
    p = np.asarray(p, float)
    return np.log(p / (1.0 - p))


def phi_at(beta, probabilities):
    """φ̄_P = (logit P − β0)/β1 for each row of ``beta`` (B, 2) and each P. Returns (B, nP)."""
    beta = np.atleast_2d(beta)
    lp = logit(np.atleast_1d(probabilities))
    with np.errstate(divide="ignore", invalid="ignore"):
        return (lp[None, :] - beta[:, :1]) / beta[:, 1:2]


def estimator(x, s, m, method="auto"):
    """The per-combination estimator, batched: returns beta (B,2), sep (B,), used_firth (B,), ok (B,).

    ``method``: ``"auto"`` (MLE unless separated, then Firth), ``"mle"`` (MLE always; separated
    rows are returned with ``ok = False``) or ``"firth"`` (Firth always). Constant-outcome rows
    get NaN coefficients and ``ok = False``.
    """
    s = np.atleast_2d(np.asarray(s, float))
    m = np.atleast_2d(np.asarray(m, float))
    x = np.asarray(x, float)
    B = s.shape[0]
    X = np.stack([np.ones_like(x), x], axis=-1)
    sep = separation_1d(x, s, m)
    beta = np.full((B, 2), np.nan)
    ok = np.zeros(B, bool)
    used_firth = np.zeros(B, bool)
    fitted = sep != SEP_CONSTANT
    if method == "firth":
        want_firth = fitted
    elif method == "auto":
        want_firth = fitted & (sep != SEP_NONE)
    elif method == "mle":
        want_firth = np.zeros(B, bool)
    else:
        raise ValueError(f"method must be auto, mle or firth, not {method!r}")
    want_mle = fitted & ~want_firth
    for mask, meth in ((want_mle, "mle"), (want_firth, "firth")):
        if mask.any():
            Xi = X if X.ndim == 2 else X[mask]
            b, conv, _ = fit_logistic(Xi, s[mask], m[mask], method=meth)
            beta[mask] = b
            ok[mask] = conv if meth == "firth" else conv & (sep[mask] == SEP_NONE)
            used_firth[mask] = meth == "firth"
    return beta, sep, used_firth, ok


def _bca_levels(x, cx, cy, cf, probabilities, point, samples, method, level):
    """BCa-adjusted percentile levels (Efron 1987), per P: returns (alpha_lo, alpha_hi) arrays.

    Bias correction z0 from the share of resamples below the point estimate; acceleration from
    the leave-one-trial-out jackknife (one refit per distinct (φ̄, outcome) cell, weighted by its
    count).
    """
    from scipy.stats import norm

    a2 = (1.0 - level) / 2.0
    B = samples.shape[0]
    below = (samples < point[None, :]).sum(0) + 0.5 * (samples == point[None, :]).sum(0)
    frac = np.clip(below / B, 1.0 / (2 * B), 1 - 1.0 / (2 * B))
    z0 = norm.ppf(frac)
    nc = cf.size
    jk = np.repeat(cf[None, :], nc, 0) - np.eye(nc)
    js, jm = jk * cy[None, :], jk
    beta, sep, _, ok = estimator(cx, js, jm, method=method)
    th = phi_at(beta, probabilities)
    good = ok & np.all(np.isfinite(th), -1)
    acc = np.zeros(point.size)
    if good.sum() >= 2:
        w = cf[good]
        thg = th[good]
        mean = np.sum(w[:, None] * thg, 0) / w.sum()
        d = mean[None, :] - thg
        num = np.sum(w[:, None] * d**3, 0)
        den = 6.0 * np.sum(w[:, None] * d**2, 0) ** 1.5
        acc = np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)
    out = []
    for z in (norm.ppf(a2), norm.ppf(1 - a2)):
        out.append(norm.cdf(z0 + (z0 + z) / (1 - acc * (z0 + z))))
    return out[0], out[1]


def bootstrap_phi(x, s, m, probabilities, n_boot=1000, seed=0, method="auto", level=0.95,
                  return_samples=False, ci="percentile"):
    """Percentile bootstrap CI of φ̄_P for one combination.

    ``x``, ``s``, ``m``: the combination's grouped data (distinct φ̄ values, clogs, trials).
    ``seed``: an int, a sequence of ints, or a ``numpy.random.Generator``.
    Returns a dict: ``lo``, ``hi`` (nP,), ``samples`` (n_boot, nP) if asked, ``frac_separated``,
    ``frac_constant`` (fractions of resamples), ``frac_failed`` (non-converged fits, dropped),
    ``ci_used`` (the interval computed: BCa falls back to percentile when the point estimate is not
    finite).
    """
    x = np.asarray(x, float)
    s = np.asarray(s, float)
    m = np.asarray(m, float)
    probabilities = np.atleast_1d(np.asarray(probabilities, float))
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    # cells: (x, y=1, s) and (x, y=0, m-s), zero-count cells dropped
    cx = np.concatenate([x, x])
    cy = np.concatenate([np.ones_like(x), np.zeros_like(x)])
    cf = np.concatenate([s, m - s])
    keep = cf > 0
    cx, cy, cf = cx[keep], cy[keep], cf[keep]
    N = int(round(cf.sum()))
    nP = probabilities.size
    if N == 0:
        nan = np.full(nP, np.nan)
        return {"lo": nan, "hi": nan, "samples": np.full((0, nP), np.nan), "frac_separated": np.nan,
                "frac_constant": np.nan, "frac_failed": np.nan}
    counts = rng.multinomial(N, cf / cf.sum(), size=n_boot).astype(float)
    bs = counts * cy[None, :]
    bm = counts
    beta, sep, used_firth, ok = estimator(cx, bs, bm, method=method)
    phis = phi_at(beta, probabilities)
    const = sep == SEP_CONSTANT
    any_clog = bs.sum(-1) > 0
    phis[const & ~any_clog] = np.inf
    phis[const & any_clog] = -np.inf
    failed = ~ok & ~const
    good = ~failed
    vals = phis[good]
    a = (1.0 - level) / 2.0
    if ci not in ("percentile", "bca"):
        raise ValueError("ci must be 'percentile' or 'bca'")
    ci_used = ci
    if ci == "bca" and vals.shape[0] > 0:
        pb, psep, _, pok = estimator(x, s[None], m[None], method=method)
        point = phi_at(pb, probabilities)[0]
        if not (pok[0] and np.all(np.isfinite(point))):
            # BCa's bias correction needs a finite point estimate (β1 = 0: no φ̄ trend, φ̄_P
            # undefined); the percentile interval of the resamples is still defined.
            ci_used = "percentile (BCa undefined: point estimate not finite)"
    if vals.shape[0] == 0:
        lo = hi = np.full(nP, np.nan)
    elif ci_used == "bca":
        alo, ahi = _bca_levels(x, cx, cy, cf, probabilities, point, vals, method, level)
        lo = np.array([np.quantile(vals[:, j], alo[j], method="inverted_cdf") for j in range(nP)])
        hi = np.array([np.quantile(vals[:, j], ahi[j], method="inverted_cdf") for j in range(nP)])
    else:
        lo = np.quantile(vals, a, axis=0, method="inverted_cdf")
        hi = np.quantile(vals, 1.0 - a, axis=0, method="inverted_cdf")
    out = {"lo": lo, "hi": hi, "frac_separated": float(np.mean((sep != SEP_NONE) & ~const)),
           "frac_constant": float(np.mean(const)), "frac_failed": float(np.mean(failed)),
           "ci_used": ci_used}
    if return_samples:
        out["samples"] = phis
    return out
