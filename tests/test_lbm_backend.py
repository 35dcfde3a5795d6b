"""The per-node physics is backend-neutral (plain functions, no Numba) and the CPU backend
compiles each of them to the same numbers."""
import inspect

import numpy as np

from solver.lbm import collision, cpu, equilibrium, forcing, psm_node
from solver.lbm.lattice import C, W, Q


def test_per_node_modules_hold_no_numba():
    for mod in (collision, equilibrium, forcing, psm_node):
        src = inspect.getsource(mod)
        assert "numba" not in src and "njit" not in src, mod.__name__


def test_cpu_backend_compiles_each_per_node_function_to_the_same_numbers():
    rng = np.random.default_rng(1)
    f = tuple(W * (1.0 + 0.02 * rng.standard_normal(Q)) + 0.01 * W * (C @ rng.standard_normal(3)))
    rho, jx, jy, jz = collision.moments(f)
    u = (jx / rho, jy / rho, jz / rho)
    F = (1e-5, -2e-5, 3e-5)
    feq = equilibrium.equilibrium(rho, *u)
    feqs = equilibrium.equilibrium(rho, 0.01, 0.0, -0.02)
    cases = [
        (equilibrium.equilibrium, cpu.equilibrium, (rho, *u)),
        (collision.moments, cpu.moments, (f,)),
        (collision.collide_trt, cpu.collide_trt, (f, feq, 1.25, 1.1)),
        (collision.trt_guo_post, cpu.trt_guo_post, (f, rho - 1.0, rho, *u, *F, 1.25, 1.1)),
        (forcing.guo_source, cpu.guo_source, (*u, *F, 1.25, 1.1)),
        (psm_node.psm_nebb, cpu.psm_nebb, (f, feq, feqs)),
        (psm_node.psm_superposition, cpu.psm_superposition, (f, feq, feqs, 1.25)),
        (psm_node.momentum_of, cpu.momentum_of, (feq,)),
        (psm_node.psm_trt_guo_post, cpu.psm_trt_guo_post,
         (f, rho - 1.0, rho, *u, *F, 1.25, 1.1, 0.4, 0.01, 0.0, -0.02, 1.0)),
    ]
    for plain, compiled, args in cases:
        a = np.array(plain(*args), dtype=float)
        b = np.array(compiled(*args), dtype=float)
        assert np.allclose(a, b, rtol=0, atol=1e-15), plain.__name__
