"""CUDA backend of the per-node physics: the generated, backend-neutral per-node functions of
:mod:`solver.lbm.collision`, :mod:`solver.lbm.equilibrium`, :mod:`solver.lbm.forcing` and
:mod:`solver.lbm.psm_node`, the node compositions of :mod:`solver.lbm.kernels` (``node_fluid``,
``node_psm``: moments → Guo velocity → collision) and the solid fraction and weighting of
:mod:`solver.lbm.psm` (``eps_node``, ``b_weight``), each compiled as a numba-cuda device
function from its own Python source. The CPU backend (:mod:`solver.lbm.cpu`) compiles the same
sources with Numba's CPU target: the physics is written once.

A function's global callees are rebound to their device versions (:func:`device`), so a device
function never calls CPU code. Under numba-cuda's simulator (``NUMBA_ENABLE_CUDASIM=1``) the
device functions run as Python with NumPy scalars (float32 stays float32); on a device the
precision-generic constants of :mod:`solver.lbm._typed` get CUDA overloads typed like the CPU
ones. Default CUDA math (no fast-math: IEEE division and square root).
"""
from __future__ import annotations

import types as _pytypes

import numpy as np
from numba import cuda

from solver import backend as _backend
from solver.lbm import _typed
from solver.lbm import collision as _collision
from solver.lbm import equilibrium as _equilibrium
from solver.lbm import forcing as _forcing
from solver.lbm import kernels as _kernels
from solver.lbm import psm as _psm
from solver.lbm import psm_node as _psm_node


def device(fn, **callees):
    """``fn`` (a plain function, or a Numba dispatcher's Python source) compiled as a CUDA device
    function, with the globals named in ``callees`` replaced (their device versions)."""
    py = getattr(fn, "py_func", fn)
    g = dict(py.__globals__)
    g.update(callees)
    clone = _pytypes.FunctionType(py.__code__, g, py.__name__, py.__defaults__, py.__closure__)
    clone.__doc__ = py.__doc__
    clone.__qualname__ = py.__qualname__
    return cuda.jit(device=True)(clone)


def _register_typed_constants():
    """CUDA overloads of ``consts`` and ``like`` (the CPU ones are in :mod:`solver.lbm._typed`)."""
    from numba.cuda.extending import overload

    @overload(_typed.consts, target="cuda", inline="always")
    def _consts(x):
        c = tuple((np.float32 if _typed._is32(x) else np.float64)(v) for v in _typed.VALUES)
        a, b, c2, d, e, f, g, h, i = c

        def impl(x):
            return (a, b, c2, d, e, f, g, h, i)
        return impl

    @overload(_typed.like, target="cuda", inline="always")
    def _like(x, v):
        if _typed._is32(x):
            return lambda x, v: np.float32(v)
        return lambda x, v: np.float64(v)


if not _backend.simulated():
    _register_typed_constants()

equilibrium = device(_equilibrium.equilibrium)
moments = device(_collision.moments)
collide_trt = device(_collision.collide_trt)
trt_guo_post = device(_collision.trt_guo_post)
guo_source = device(_forcing.guo_source)
psm_nebb = device(_psm_node.psm_nebb)
psm_superposition = device(_psm_node.psm_superposition)
momentum_of = device(_psm_node.momentum_of)
psm_trt_guo_post = device(_psm_node.psm_trt_guo_post)
node_fluid = device(_kernels.node_fluid, moments=moments, trt_guo_post=trt_guo_post)
node_psm = device(_kernels.node_psm, moments=moments, psm_trt_guo_post=psm_trt_guo_post)
eps_linear = device(_psm.eps_linear)
eps_node = device(_psm.eps_node, eps_linear=eps_linear)
b_weight = device(_psm.b_weight)
