"""``lbm-dem``: the coupled LBM–DEM solver (``solver.run_trial``), docs/design.md §5."""
from __future__ import annotations

from pathlib import Path

from ..errors import CampaignError

NAME = "lbm-dem"


#: The lattice-realised geometry a grid point runs in (the solver's snapped w/d, a/d, h/d, l/d):
#: planned, written into the dataset, and read by the analysis without importing the solver.
GEOMETRY_KEYS = ("w_d_effective", "a_d_effective", "h_d_effective", "l_d_effective")


def derive(spec, params: dict) -> dict:
    """The derived parameters of a grid point, with the lattice-realised geometry."""
    from solver.errors import ParameterError
    from solver.trial.derive import derive as _derive
    try:
        der = dict(_derive(params, spec.scene))
    except ParameterError as exc:
        raise CampaignError(f"grid.{exc.field}", exc.message) from None
    realised = build_scene(spec, params).derived
    der.update({k: float(realised[k]) for k in GEOMETRY_KEYS})
    return der


def build_scene(spec, params: dict):
    """The solver's Scene of one grid point; bad parameters become a one-line CampaignError."""
    from solver import Scene
    from solver.errors import ParameterError
    opts = {}
    if spec.scene.hydrodynamic_radius == "calibrated":
        from ..hydro_radius import radius_offset
        opts["radius_offset_lu"] = radius_offset(spec.scene.resolution, spec.scene.collision,
                                                 spec.scene.tau)
    try:
        return Scene.from_campaign(params, spec.scene, **opts)
    except ParameterError as exc:
        raise CampaignError(f"grid.{exc.field}" if exc.field in params else f"scene.{exc.field}",
                            exc.message) from None


def run(spec, params: dict, seed: int, checkpoint=None) -> dict:
    from solver import run_trial
    from ..checkpointing import FileCheckpoint
    scene = build_scene(spec, params)
    ckpt = FileCheckpoint(checkpoint) if checkpoint else None
    result = run_trial(scene, seed, checkpoint=ckpt)
    return result.as_record()


def checkpoint_progress(path) -> dict:
    """Where the trial whose checkpoint is the file ``path`` had got to
    (:func:`solver.trial.run.checkpoint_progress`); CampaignError naming the file when it is not
    a checkpoint this solver can read."""
    from solver.errors import ParameterError
    from solver.trial.checkpoint import CheckpointError
    from solver.trial.run import checkpoint_progress as _progress
    try:
        return _progress(Path(path).read_bytes())
    except (OSError, CheckpointError, ParameterError) as exc:
        raise CampaignError("checkpoint", f"{path}: {exc}") from None


#: What :func:`cost_seconds` projects, as ``clog plan`` says it.
COST_BASIS = ("projected from the tier's measured seconds per coupled step (clog bench accuracy, "
              "on the paper's reference scene) × each point's LBM steps to D̄ stop × its fluid nodes "
              "relative to that scene. A clogged trial stops earlier; a small reduced scene costs "
              "more than its node count says (measured on the demo campaign: 2.1× the estimate "
              "with 1 worker, 4.6× with 2; docs/perf-notes.md)")


def cost_seconds(spec, params: dict, derived: dict) -> float | None:
    """Projected wall seconds of one trial run to D̄ stop at the tier's measured step rate (see
    :data:`COST_BASIS`); None when the tier has no measured rate (custom numerics, no budget)."""
    from solver.verification.accuracy import reference_scene
    from ..collect import fidelity_attrs
    sps = fidelity_attrs(spec).get("fidelity_seconds_per_step")
    if sps is None:
        return None
    sc = spec.scene
    ref_nodes = reference_scene(sc.resolution, sc.collision, sc.tau, sc.precision).derived["fluid_nodes"]
    nodes = build_scene(spec, params).derived["fluid_nodes"]
    return float(sps) * float(derived["lbm_steps_estimate"]) * float(nodes) / float(ref_nodes)
