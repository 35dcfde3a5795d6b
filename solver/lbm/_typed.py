"""Precision-generic constants for the generated per-node functions.

Numba types a float literal as float64, and float32 × float64 promotes to float64, so a float32
kernel written with literals computes in float64 (half the SIMD width, a cvt per load and store).
The per-node functions therefore take their constants from :func:`consts` and cast the float64
PSM fields with :func:`like`, both typed after a float32/float64 argument; LLVM folds the casts.
"""
import numpy as np
from numba import types
from numba.extending import overload

#: 1, ½, 3/2, 3, 9/2, 9, w_0 = 1/3, w_1 = 1/18, w_2 = 1/36 (D3Q19 weights, lattice units)
VALUES = (1.0, 0.5, 1.5, 3.0, 4.5, 9.0, 1.0 / 3.0, 1.0 / 18.0, 1.0 / 36.0)


def consts(x):
    """(1, ½, 3/2, 3, 9/2, 9, w0, w1, w2) in the float type of ``x``."""
    t = type(x) if isinstance(x, (np.floating,)) else float
    return tuple(t(v) for v in VALUES)


def like(x, v):
    """``v`` cast to the float type of ``x``."""
    return (type(x) if isinstance(x, np.floating) else float)(v)


def _is32(x):
    return isinstance(x, types.Float) and x.bitwidth == 32


@overload(consts, inline="always")
def _consts(x):
    if _is32(x):
        c = tuple(np.float32(v) for v in VALUES)
    else:
        c = tuple(np.float64(v) for v in VALUES)
    a, b, c2, d, e, f, g, h, i = c

    def impl(x):
        return (a, b, c2, d, e, f, g, h, i)
    return impl


@overload(like, inline="always")
def _like(x, v):
    if _is32(x):
        return lambda x, v: np.float32(v)
    return lambda x, v: np.float64(v)
