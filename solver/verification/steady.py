"""Stepping a verification case's fluid to a steady state (shared by the LBM, sphere-array and
lbmpy cross-check cases)."""
from __future__ import annotations

import numpy as np


def run_to_steady(fl, probe, chunk=500, rtol=1e-9, max_steps=400_000):
    """Step ``fl`` in chunks until ``probe()`` changes by ≤ ``rtol`` relative between chunks (or
    ``max_steps``); returns the last probe value."""
    prev = None
    while fl.time < max_steps:
        fl.step(chunk)
        v = probe()
        if not np.isfinite(v):
            raise FloatingPointError("LBM diverged (NaN)")
        if prev is not None and abs(v - prev) <= rtol * abs(v):
            return v
        prev = v
    return v
