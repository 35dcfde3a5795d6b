"""solver: the physics of the campaign (LBM, DEM, DLVO, coupling, the test cell, one trial).

Public seam (docs/design.md §2): ``Scene``, ``run_trial(scene, seed, ...) -> TrialResult``.
"""
from . import _llvm_options  # noqa: F401  (first: identical compiled code in every process)
from .trial.run import Scene, TrialResult, run_trial  # noqa: F401
