"""Verification cases of the solver, grouped (``lbm``, ``dem``, ``coupled``, ``stability``).

Each case is a public function taking its physical/numerical parameters (with defaults) and
returning a :class:`Record`. Modules register their cases with :func:`register`; ``clog verify``
runs them through :func:`run_cases`. The solver does no I/O: printing and JSON writing are the
CLI's job.
"""
from .registry import Record, register, cases, case_names, run_cases, GROUPS  # noqa: F401

# Case modules register themselves on import. A group whose module is not present yet is skipped.
import importlib as _importlib

for _mod in ("lbm", "sphere_array", "psm_interior", "dem", "coupled", "stability", "hydrodynamic_radius", "lbmpy_psm", "arch_hold",
             "precision"):
    try:
        _importlib.import_module(f"{__name__}.{_mod}")
    except ModuleNotFoundError as _exc:  # only the case module itself may be missing
        if _exc.name != f"{__name__}.{_mod}":
            raise
