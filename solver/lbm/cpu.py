"""CPU backend of the per-node physics: the generated, backend-neutral per-node functions of
:mod:`solver.lbm.equilibrium`, :mod:`solver.lbm.collision`, :mod:`solver.lbm.forcing` and
:mod:`solver.lbm.psm_node` (plain Python: tuples in, tuples out, constants from
:mod:`solver.lbm._typed`), compiled with Numba under the generator's options
(``solver.lbm._jit.JIT_OPTIONS``: cached, ``error_model='numpy'``, the fast-math flags that
keep NaN visible). The fused kernels of :mod:`solver.lbm.kernels` (and :mod:`solver.lbm.kernels_sc3`) are composed of these. Another
backend compiles the same functions its own way (a GPU one as device functions) and composes its
own kernels; the physics is written once.
"""
from numba import njit

from solver.lbm import collision as _collision
from solver.lbm import equilibrium as _equilibrium
from solver.lbm import forcing as _forcing
from solver.lbm import psm_node as _psm_node
from solver.lbm._jit import JIT_OPTIONS


def _jit(fn):
    return njit(**JIT_OPTIONS)(fn)


equilibrium = _jit(_equilibrium.equilibrium)
moments = _jit(_collision.moments)
collide_trt = _jit(_collision.collide_trt)
trt_guo_post = _jit(_collision.trt_guo_post)
guo_source = _jit(_forcing.guo_source)
psm_nebb = _jit(_psm_node.psm_nebb)
psm_superposition = _jit(_psm_node.psm_superposition)
momentum_of = _jit(_psm_node.momentum_of)
psm_trt_guo_post = _jit(_psm_node.psm_trt_guo_post)
psm_sc3 = _jit(_psm_node.psm_sc3)
psm_sc3_trt_guo_post = _jit(_psm_node.psm_sc3_trt_guo_post)
