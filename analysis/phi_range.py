"""Where a fitted φ̄ value lies: inside the tested range, extrapolated, beyond the physical range.

A φ̄_P estimate or CI end of the log-odds fit is a number on the whole real line, but only part
of it means anything:

* ``tested`` — within the φ̄ range that has finished trials: read as an estimate.
* ``extrapolated`` — outside the tested range but inside the physical range [0, 0.36]: the
  model's continuation where no trial was run; say so, and never plot it as if measured.
* ``censored`` — outside the physical range (φ̄ < 0 or φ̄ > 0.36, e.g. φ̄5 = −0.06, or a CI end
  of 7.9e14 from a resample with an almost flat curve): the value is *censored at the bound* —
  stored as 0 or 0.36 (the unclipped number kept beside it) and read as "≤ 0" / "≥ 0.36".
* ``unbounded`` — ±∞: the bootstrap gives no bound on that side.
* ``none`` — no value (NaN).

:func:`phi_flags` labels values, :func:`censor` clips them, :func:`phi_text` writes one as text.
"""
from __future__ import annotations

import numpy as np

__all__ = ["PHI_PHYSICAL", "FLAGS", "phi_flags", "censor", "phi_text", "shown_as_measured"]

#: The physical range of the solid fraction φ̄ (the campaign's allowed φ̄ axis).
PHI_PHYSICAL = (0.0, 0.36)
FLAGS = ("tested", "extrapolated", "censored", "unbounded", "none")


def phi_flags(values, tested_min, tested_max, physical=PHI_PHYSICAL) -> np.ndarray:
    """Label each value (array) with one of :data:`FLAGS` (an array of str, same shape)."""
    v = np.asarray(values, float)
    lo_t = np.broadcast_to(np.asarray(tested_min, float), v.shape)
    hi_t = np.broadcast_to(np.asarray(tested_max, float), v.shape)
    out = np.full(v.shape, "none", dtype=object)
    with np.errstate(invalid="ignore"):
        fin = np.isfinite(v)
        out[np.isinf(v)] = "unbounded"
        out[fin] = "extrapolated"
        out[fin & (v >= lo_t) & (v <= hi_t)] = "tested"
        out[fin & ((v < physical[0]) | (v > physical[1]))] = "censored"
    return out.astype(str)


def censor(values, physical=PHI_PHYSICAL) -> np.ndarray:
    """Finite values clipped into the physical range; ±∞ and NaN unchanged."""
    v = np.asarray(values, float)
    return np.where(np.isfinite(v), np.clip(v, *physical), v)


def phi_text(value, flag, unclipped=None, digits=4) -> str:
    """"0.0317", "0.41 (extrapolated)", "≤ 0 (censored)", "+∞ (unbounded)", "–"."""
    flag = str(flag)
    v = float(value)
    if flag == "none" or np.isnan(v):
        return "–"
    if flag == "unbounded":
        return ("+∞" if v > 0 else "−∞") + " (unbounded)"
    if flag == "censored":
        raw = v if unclipped is None else float(unclipped)
        return (f"≤ {PHI_PHYSICAL[0]:g}" if raw < PHI_PHYSICAL[0] else f"≥ {PHI_PHYSICAL[1]:g}") \
            + " (censored)"
    txt = f"{v:.{digits}g}"
    return txt + " (extrapolated)" if flag == "extrapolated" else txt


def shown_as_measured(flags) -> np.ndarray:
    """True where a value may be drawn as an estimate (only ``tested``)."""
    return np.asarray(flags).astype(str) == "tested"
