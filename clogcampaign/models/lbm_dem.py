"""``lbm-dem``: the coupled LBM–DEM solver (``solver.run_trial``), docs/design.md §5."""
from __future__ import annotations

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
