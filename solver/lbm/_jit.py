"""Numba options of the compiled LBM code, one definition for the generator
(:mod:`solver.lbm._codegen` writes them into the kernels' decorators) and the CPU backend
(:mod:`solver.lbm.cpu` compiles the per-node functions with them)."""
#: LLVM fast-math flags (no nnan/ninf: NaN must still show)
FASTMATH = {"contract", "reassoc", "arcp", "nsz"}
#: error_model='numpy': 1/ρ gives inf instead of raising ZeroDivisionError (the raise is an early
#: loop exit that stops LLVM vectorising the z loop; docs/perf-notes.md)
JIT_OPTIONS = {"cache": True, "error_model": "numpy", "fastmath": FASTMATH}
