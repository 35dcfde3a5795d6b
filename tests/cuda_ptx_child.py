"""Compiles every kernel of the CUDA backend to PTX for compute capability 9.0 (H100) with no GPU
and no driver; tests/test_cuda_ptx.py runs it in a child process (numba-cuda must be imported
without NUMBA_ENABLE_CUDASIM). Prints one JSON line: {"skip": reason} if NVVM/NVRTC cannot be
found, else {"kernels": [{"kernel", "sig", "ptx_chars", "entry", "seconds", "registers",
"spill_bytes"} or {"kernel", "sig", "error"}, ...], "ptxas": path or None}.

The signatures are the ones the backend launches with: CudaFluid.step, the coupling phases of
CudaCoupledSystem and the bandwidth benchmark run against a stand-in for numba.cuda (host arrays
for device arrays, kernels that record the numba-cuda type of each argument), over BGK and TRT,
f32 and f64, NEBB and superposition, walls and a moving particle. numba-cuda 0.30.4 asks the
driver for the current device's compute capability when a kernel calls a device function
(CUDADispatcher.compile_device, dispatcher.py); that one query is answered (9, 0) here, as an
H100 would, so the device functions are typed and compiled for the same target as the kernel.
Register use: ptxas -v on each PTX (ptxas comes with the nvidia-cuda-nvcc wheel; no driver).
"""
from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
import types as _pytypes

import numpy as np

CC = (9, 0)


def _toolkit_missing():
    """Why NVVM, libdevice or NVRTC cannot be found (None: all found)."""
    from numba.cuda.cudadrv import error, nvrtc, nvvm
    missing = (ImportError, OSError, RuntimeError, error.NvvmSupportError, error.NvrtcSupportError)
    try:   # NvvmSupportError; DynamicLibNotFoundError (a RuntimeError) from cuda.pathfinder; libdevice
        nvvm.NVVM()
        nvvm.LibDevice()
        nvrtc.get_supported_ccs()
    except missing as e:
        return f"{type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''}"
    return None


class _Dev(np.ndarray):
    """A host array standing in for a numba-cuda device array (same numba type: C-contiguous)."""

    def copy_to_host(self):
        return np.array(self)

    def copy_to_device(self, a):
        self[...] = a


def _fake_cuda():
    to_device = lambda a: np.array(a).view(_Dev)                         # noqa: E731
    device_array = lambda shape, dtype=np.float64: np.zeros(shape, dtype).view(_Dev)  # noqa: E731
    return _pytypes.SimpleNamespace(to_device=to_device, device_array=device_array,
                                    synchronize=lambda: None)


class _Recorder:
    """Stands for a kernel: ``k[grid, block](*args)`` records the numba-cuda argument types."""

    def __init__(self, kernel, seen):
        self.kernel, self.seen = kernel, seen

    def __getitem__(self, config):
        from numba.cuda.typing.typeof import Purpose, typeof

        def launch(*args):
            sig = tuple(typeof(np.asarray(a) if isinstance(a, np.ndarray) else a, Purpose.argument)
                        for a in args)
            self.seen.setdefault((self.kernel.py_func.__name__, sig), self.kernel)
        return launch


def _record_launches():
    """{(kernel name, argument types): kernel} over the backend's launches."""
    from solver.coupling import cuda_map, cuda_system, system
    from solver.coupling.mapping import METHODS, NodeGrid
    from solver.lbm import cuda_bench, cuda_fluid, cuda_kernels

    seen: dict = {}
    fake = _fake_cuda()
    rec_k = _pytypes.SimpleNamespace(**{n: _Recorder(getattr(cuda_kernels, n), seen)
                                        for n in ("aa_even", "aa_odd", "ghost_copy", "copy")})
    rec_m = _pytypes.SimpleNamespace(BLOCK=cuda_map.BLOCK, **{n: _Recorder(getattr(cuda_map, n), seen)
                                     for n in ("map_eps", "map_finish", "gather", "clear")})
    saved = [(cuda_fluid, "cuda"), (cuda_fluid, "_k"), (cuda_system, "cuda"), (cuda_system, "_cm"),
             (cuda_bench, "cuda"), (cuda_bench, "_k")]
    old = [getattr(m, a) for m, a in saved]
    cuda_fluid.cuda = cuda_system.cuda = cuda_bench.cuda = fake
    cuda_fluid._k = cuda_bench._k = rec_k
    cuda_system._cm = rec_m
    try:
        shape = (8, 5, 8)
        solid = np.zeros(shape, np.uint8)
        solid[0] = solid[-1] = 1
        for dtype in (np.float32, np.float64):
            for collision in ("bgk", "trt"):
                for superposition in (False, True):
                    f = cuda_fluid.CudaFluid(shape, 0.8, dtype=dtype, collision=collision,
                                             body_force=(0.0, 0.0, 1e-5), solid=solid, psm=True,
                                             superposition=superposition)
                    f.step(2)
                    grid = NodeGrid(*shape, 1, True)
                    cs = _pytypes.SimpleNamespace(
                        grid=grid, fluid=f, units=_pytypes.SimpleNamespace(dx_si=1e-6, dt_si=1e-7),
                        method=sorted(METHODS)[0], exact_n_sub=4, radius_offset_lu=0.0,
                        _eps_sum=fake.to_device(np.zeros(f.S)), _usacc=fake.to_device(np.zeros(3 * f.S)),
                        _P=None, _on_fluid=False, bytes_to_device=0, bytes_to_host=0)
                    for name in ("_args", "_clear_map", "_map_and_scatter", "_gather"):
                        setattr(cs, name, getattr(cuda_system.CudaCoupledSystem, name).__get__(cs))
                    cs._lattice_radius = system.CoupledSystem._lattice_radius.__get__(cs)
                    s = _pytypes.SimpleNamespace(position=np.array([[3e-6, 2e-6, 4e-6]]),
                                                 radius=np.array([1.6e-6]), velocity=np.zeros((1, 3)),
                                                 omega=np.zeros((1, 3)))
                    live = np.array([0])
                    cs._map_and_scatter(s, live)
                    cs._gather(live)
                    cs._clear_map()
        cuda_bench.copy_bandwidth(4096, repeats=1)
    finally:
        for (m, a), v in zip(saved, old):
            setattr(m, a, v)
    return seen


def _ptxas():
    try:
        import nvidia.cuda_nvcc as n
        p = os.path.join(list(n.__path__)[0], "bin", "ptxas")
        if os.path.exists(p):
            return p
    except ImportError:
        pass
    return shutil.which("ptxas")


def _registers(ptxas, ptx, entry):
    """(registers, spill store bytes) of ``entry`` from ptxas -v for sm_90 (raises if ptxas fails)."""
    with tempfile.TemporaryDirectory() as d:
        src = os.path.join(d, "k.ptx")
        with open(src, "w") as fh:
            fh.write(ptx)
        r = subprocess.run([ptxas, f"-arch=sm_{CC[0]}{CC[1]}", "-v", src, "-o", os.path.join(d, "k.cubin")],
                           capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"ptxas failed on {entry}: {r.stderr.strip().splitlines()[-1:]}")
    out = r.stdout + r.stderr
    regs = re.findall(r"Used (\d+) registers", out)
    spill = re.findall(r"(\d+) bytes spill stores", out)
    return (int(regs[-1]) if regs else None), (int(spill[-1]) if spill else None)


def main():
    if os.environ.get("NUMBA_ENABLE_CUDASIM", "0") not in ("", "0"):
        raise SystemExit("NUMBA_ENABLE_CUDASIM must be unset")
    why = _toolkit_missing()
    if why is not None:
        print(json.dumps({"skip": f"NVVM/NVRTC not found ({why}); pip install '.[cuda]'"}))
        return
    import numba.cuda.dispatcher as _disp
    from numba import cuda
    _disp.get_current_device = lambda: _pytypes.SimpleNamespace(compute_capability=CC)

    seen = _record_launches()
    ptxas = _ptxas()
    rows = []
    for (name, sig), kernel in sorted(seen.items(), key=lambda kv: (kv[0][0], str(kv[0][1]))):
        t = time.perf_counter()
        try:
            ptx, _ = cuda.compile_ptx(kernel.py_func, sig, cc=CC)
        except Exception as e:    # a typing or lowering error: the test fails, naming it
            rows.append({"kernel": name, "sig": ", ".join(str(a) for a in sig),
                         "error": f"{type(e).__name__}: {' '.join(str(e).split())[:600]}"})
            continue
        dt = time.perf_counter() - t
        entries = re.findall(r"^\.visible \.entry (\S+?)\(", ptx, re.M)
        entry = next((e for e in entries if name in e), None)
        regs, spill = _registers(ptxas, ptx, entry) if (ptxas and entry) else (None, None)
        rows.append({"kernel": name, "sig": ", ".join(str(a) for a in sig), "ptx_chars": len(ptx),
                     "entry": entry, "target": bool(re.search(rf"^\.target sm_{CC[0]}{CC[1]}", ptx, re.M)),
                     "seconds": round(dt, 2), "registers": regs, "spill_bytes": spill})
    print(json.dumps({"kernels": rows, "ptxas": ptxas}))


if __name__ == "__main__":
    main()
