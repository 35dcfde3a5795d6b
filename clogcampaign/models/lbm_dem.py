"""``lbm-dem``: the coupled LBM–DEM solver (``solver.run_trial``), docs/design.md §5."""
from __future__ import annotations

from ..errors import CampaignError

NAME = "lbm-dem"


def derive(spec, params: dict) -> dict:
    from solver.errors import ParameterError
    from solver.trial.derive import derive as _derive
    try:
        return _derive(params, spec.scene)
    except ParameterError as exc:
        raise CampaignError(f"grid.{exc.field}", exc.message) from None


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
