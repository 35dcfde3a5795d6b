"""Which machine runs the LBM and the coupling: ``cpu`` (Numba on the host, the default) or
``cuda`` (numba-cuda on an NVIDIA device, the optional extra ``cuda``; docs/gpu.md).

The choice is a numerics key of the scene (``scene.backend``), like the precision: it changes
where the arithmetic runs and, in the last bits, its rounding, never the physics (the per-node
functions are the same). :func:`require` says in one line why a backend cannot run here.
"""
from __future__ import annotations

import importlib.util
import os

from solver.errors import ParameterError

#: the backends by name; the first is the default
BACKENDS = ("cpu", "cuda")
DEFAULT = BACKENDS[0]
INSTALL_HINT = "pip install 'clogcampaign[cuda]' (numba-cuda)"


def check_name(name, field: str = "backend") -> str:
    """``name`` if it is a backend, else a ParameterError naming ``field`` and the choices."""
    if name not in BACKENDS:
        raise ParameterError(field, f"must be one of {', '.join(BACKENDS)}; got {name!r}")
    return name


def simulated() -> bool:
    """True when numba-cuda runs kernels in its CPU simulator (NUMBA_ENABLE_CUDASIM=1)."""
    return os.environ.get("NUMBA_ENABLE_CUDASIM", "0") not in ("", "0")


def unavailable_reason(name: str) -> str | None:
    """Why backend ``name`` cannot run in this process (None: it can)."""
    check_name(name)
    if name == "cpu":
        return None
    if importlib.util.find_spec("numba_cuda") is None:
        return f"needs the optional extra: {INSTALL_HINT}"
    from numba import cuda
    if not cuda.is_available():
        return ("no usable CUDA device or driver here (numba-cuda finds none); "
                "NUMBA_ENABLE_CUDASIM=1 runs the kernels in numba-cuda's CPU simulator instead")
    return None


def require(name: str, field: str = "backend") -> str:
    """``name`` if it can run here, else a one-line ParameterError naming ``field``."""
    check_name(name, field)
    why = unavailable_reason(name)
    if why is not None:
        raise ParameterError(field, f"{name}: {why}")
    return name
