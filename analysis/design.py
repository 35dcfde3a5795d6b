"""Sequential design of φ̄: which φ̄ values the next round of trials of one combination runs.

Pure and deterministic: the next batch depends only on the allowed φ̄ values and the finished
trials so far (their φ̄ and 0/1 outcome), never on a random draw, the order the trials finished
in, or solver internals. The campaign runner calls :func:`next_phis` once per round.

The rule, in order:

1. **No trial yet**: the batch is spread evenly over the allowed φ̄ values (both ends included).
2. **Constant outcome** (no clog so far, or every trial clogged): bracketing — the batch is spread
   evenly from the most extreme tested φ̄ to the end of the allowed range the transition must lie
   towards (above the largest tested φ̄ when nothing clogged, below the smallest when all did).
3. **Complete separation** (every non-clogged trial below every clogged one, with allowed φ̄
   values strictly between the two): the batch is spread evenly over the gap, both edges
   included (bisection by a batch).
4. **Otherwise** (overlap, quasi-complete separation or a gap with no allowed value inside): the
   log-odds model (4.1) is fitted (maximum likelihood, Firth's penalised likelihood where the
   data are separated, as :func:`analysis.bootstrap.estimator`) and the batch is chosen greedily,
   one trial at a time, as the allowed φ̄ that most reduces the criterion
   ``Var(φ̄5) + Var(φ̄95)`` (delta method on the inverse Fisher information of the fitted model,
   the information of the finished trials plus the trials already chosen for this batch):
   a locally c-optimal design for the two quantiles the campaign reports. Ties go to the smaller
   φ̄. A fit with a non-positive or non-finite slope falls back to spreading over the region
   where 0s and 1s overlap.
"""
from __future__ import annotations

import numpy as np

from .bootstrap import estimator, logit
from .logistic import SEP_COMPLETE, SEP_CONSTANT, separation_1d

__all__ = ["allowed_values", "next_phis", "design_criterion", "RULES"]

#: What :func:`next_phis` did, for status lines and tests.
RULES = ("start", "bracket-up", "bracket-down", "bisect-gap", "c-optimal", "spread-overlap")


def allowed_values(start: float, stop: float, step: float) -> np.ndarray:
    """The allowed φ̄ values start, start + step, …, ≤ stop (rounded to 12 decimals)."""
    n = int(np.floor((stop - start) / step + 1e-9))
    return np.round(start + step * np.arange(n + 1), 12)


def _spread(values: np.ndarray, batch: int) -> np.ndarray:
    """``batch`` values evenly spread over the sorted ``values`` (ends included; repeats when the
    batch is larger than the set)."""
    if values.size == 1 or batch == 1:
        idx = np.full(batch, values.size // 2 if batch == 1 else 0)
        if values.size == 1:
            idx[:] = 0
    else:
        idx = np.rint(np.linspace(0, values.size - 1, batch)).astype(int)
    return values[idx]


def _grouped(x, y):
    x = np.asarray(x, float)
    y = np.asarray(y, bool)
    u, inv = np.unique(x, return_inverse=True)
    s = np.bincount(inv, weights=y.astype(float), minlength=u.size)
    m = np.bincount(inv, minlength=u.size).astype(float)
    return u, s, m


def design_criterion(beta, info, probabilities=(0.05, 0.95)) -> float:
    """Σ_P Var(φ̄_P) by the delta method for coefficients ``beta`` (β0, β1) and Fisher information
    ``info`` (2×2): ∇φ̄_P = −(1, φ̄_P)/β1."""
    b0, b1 = float(beta[0]), float(beta[1])
    try:
        cov = np.linalg.inv(info)
    except np.linalg.LinAlgError:
        return np.inf
    total = 0.0
    for lp in logit(np.asarray(probabilities, float)):
        phi_p = (lp - b0) / b1
        g = -np.array([1.0, phi_p]) / b1
        total += float(g @ cov @ g)
    return total


def _c_optimal(allowed, u, m, beta, batch, probabilities):
    def weights(xs):
        p = 1.0 / (1.0 + np.exp(-(beta[0] + beta[1] * xs)))
        return p * (1.0 - p)

    w = m * weights(u)
    info = np.array([[w.sum(), (w * u).sum()], [(w * u).sum(), (w * u * u).sum()]])
    wc = weights(allowed)
    # ∇φ̄_P = −(1, φ̄_P)/β1 for each P
    g = -np.stack([np.ones(len(probabilities)),
                   (logit(np.asarray(probabilities, float)) - beta[0]) / beta[1]], -1) / beta[1]
    chosen = []
    for _ in range(batch):
        # information after one more trial at each candidate, inverted in closed form (2×2)
        a = info[0, 0] + wc
        b = info[0, 1] + wc * allowed
        d = info[1, 1] + wc * allowed ** 2
        det = a * d - b * b
        with np.errstate(divide="ignore", invalid="ignore"):
            crit = sum((gp[0] ** 2 * d - 2 * gp[0] * gp[1] * b + gp[1] ** 2 * a) / det for gp in g)
        crit = np.where(det > 0, crit, np.inf)
        best = int(np.argmin(crit))          # first minimum: ties go to the smaller φ̄
        v = np.array([1.0, allowed[best]])
        info = info + wc[best] * np.outer(v, v)
        chosen.append(allowed[best])
    return np.asarray(chosen)


def next_phis(allowed, x, y, batch: int, probabilities=(0.05, 0.95)) -> tuple[np.ndarray, str]:
    """The φ̄ values of the next round and the rule that chose them (one of :data:`RULES`).

    ``allowed``: the allowed φ̄ values; ``x``, ``y``: φ̄ and clogged (0/1) of every finished trial
    of the combination so far (failed trials left out); ``batch``: trials in the round.
    Returns (sorted array of ``batch`` φ̄ values from ``allowed``, rule).
    """
    allowed = np.unique(np.asarray(allowed, float))
    if batch < 1:
        raise ValueError("batch must be ≥ 1")
    if allowed.size == 0:
        raise ValueError("no allowed φ̄ value")
    x = np.asarray(x, float)
    if x.size == 0:
        return np.sort(_spread(allowed, batch)), "start"
    u, s, m = _grouped(x, y)
    sep = int(separation_1d(u, s, m)[0])
    if sep == SEP_CONSTANT:
        if s.sum() == 0:
            return np.sort(_spread(allowed[allowed >= u.max()], batch)), "bracket-up"
        return np.sort(_spread(allowed[allowed <= u.min()], batch)), "bracket-down"
    max0, min1 = u[(m - s) > 0].max(), u[s > 0].min()
    if sep == SEP_COMPLETE and max0 < min1:
        inside = allowed[(allowed > max0) & (allowed < min1)]
        if inside.size:
            return np.sort(_spread(allowed[(allowed >= max0) & (allowed <= min1)], batch)), \
                "bisect-gap"
    beta, _, _, ok = estimator(u, s[None], m[None], method="auto")
    b = beta[0]
    if not (np.all(np.isfinite(b)) and b[1] > 0):
        lo, hi = min(max0, min1), max(max0, min1)
        return np.sort(_spread(allowed[(allowed >= lo) & (allowed <= hi)], batch)), "spread-overlap"
    return np.sort(_c_optimal(allowed, u, m, b, batch, probabilities)), "c-optimal"
