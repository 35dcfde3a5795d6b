"""The coupled step on the CUDA backend (ε mapping, scatter of B and u_s, force and torque gather
and clear as device kernels; the DEM on the host) gives the CPU backend's hydrodynamic forces and
torques (f64 to 1e-12, f32 to 1e-5 of the largest), ε and populations, with three particles in an
8³ box with wall layers: two with overlapping node sets, one wrapping in y and z, one reaching a
wall layer; linear and exact ε. Run by numba-cuda's simulator in a child process. The per-step
transfer is 80 B per particle to the device and 48 B back."""
import pytest

from cudasim import needs_numba_cuda, run_cases

CASES = ["coupled_f64", "coupled_f32", "coupled_exact_f64"]
TOL = {"f64": 1e-12, "f32": 1e-5}


@pytest.fixture(scope="module")
def results():
    return run_cases(*CASES)


@needs_numba_cuda
@pytest.mark.parametrize("name", CASES)
def test_cuda_coupled_step_equals_cpu(results, name):
    assert results[name]["err"] <= TOL[name.rsplit("_", 1)[1]], results[name]
