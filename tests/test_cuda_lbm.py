"""The LBM on the CUDA backend equals the CPU backend (f64 to 1e-12, f32 to 1e-5 relative, per
population): a fluid step (BGK and TRT with Guo forcing), a wall step (halfway bounce-back with a
ridge) and PSM steps with a moving sphere (NEBB and superposition; populations and the force
density on the solid), each an even and an odd AA step, on boxes of at most 8³ nodes, run by
numba-cuda's simulator in a child process (NUMBA_ENABLE_CUDASIM=1 before numba loads)."""
import pytest

from cudasim import needs_numba_cuda, run_cases

CASES = ["fluid_bgk_f64", "fluid_trt_f64", "fluid_trt_f32", "wall_f64", "wall_f32", "psm_f64",
         "psm_f32", "psm_superposition_f64"]
TOL = {"f64": 1e-12, "f32": 1e-5}


@pytest.fixture(scope="module")
def results():
    return run_cases(*CASES)


@needs_numba_cuda
@pytest.mark.parametrize("name", CASES)
def test_cuda_step_equals_cpu(results, name):
    tol = TOL[name.rsplit("_", 1)[1]]
    assert results[name]["err"] <= tol, results[name]
