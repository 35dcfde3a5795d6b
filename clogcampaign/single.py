"""``clog trial``: one trial of one campaign point, with the campaign's own seed for that trial."""
from __future__ import annotations

from .errors import CampaignError
from .expand import points, seed_key, trial_identity, trial_seed
from .models import get_model
from .spec import grid_values, load_campaign


def _parse_assignments(spec, assignments) -> dict:
    values = grid_values(spec)
    chosen = {}
    for a in assignments:
        if "=" not in a:
            raise CampaignError("--point", f"{a!r} is not AXIS=VALUE")
        axis, _, val = a.partition("=")
        axis = axis.strip()
        if axis not in values:
            raise CampaignError("--point", f"axis {axis!r} is not in the grid; grid axes: {', '.join(values)}")
        try:
            v = float(val)
        except ValueError:
            raise CampaignError("--point", f"{axis}: {val!r} is not a number") from None
        match = [x for x in values[axis] if abs(x - v) <= 1e-9 * max(1.0, abs(x))]
        if not match:
            raise CampaignError("--point", f"{axis}={v:g} is not a grid value; values: "
                                + ", ".join(f"{x:g}" for x in values[axis]))
        chosen[axis] = match[0]
    return chosen


def select_point(spec, assignments):
    chosen = _parse_assignments(spec, assignments)
    values = grid_values(spec)
    for axis, vals in values.items():
        if axis not in chosen and len(vals) > 1:
            zipped = [g for g in spec.zip if axis in g and any(a in chosen for a in g)]
            if not zipped:
                raise CampaignError("--point", f"give {axis}=VALUE (values: {', '.join(f'{x:g}' for x in vals)})")
    for p in points(spec):
        if all(p.params[a] == v for a, v in chosen.items()):
            return p
    raise CampaignError("--point", "no grid point has these values together (zipped axes move together)")


def run_single(file, assignments, trial_index, vtk_dir=None, every=1000, backend=None):
    """One trial of a campaign point; ``backend`` (cpu/cuda) replaces the scene's for this run."""
    spec, _ = load_campaign(file)
    if backend is not None:
        spec = spec.model_copy(update={"scene": spec.scene.model_copy(update={"backend": backend})})
    if spec.model == "lbm-dem":   # refused before anything runs or is written
        from solver.backend import require
        require(spec.scene.backend, "--backend" if backend is not None else "scene.backend")
    if spec.sampling.mode == "adaptive":
        raise CampaignError("sampling", "clog trial needs a grid campaign (mode: grid); an adaptive "
                            "campaign's φ̄ and trials come from its rounds (clog status shows them)")
    if trial_index >= spec.trials:
        raise CampaignError("--trial", f"must be < trials = {spec.trials}")
    point = select_point(spec, assignments)
    model = get_model(spec.model)
    tid = trial_identity(spec, point, trial_index)
    seed = trial_seed(spec.seed, seed_key(spec, point, trial_index, tid))   # as clog run's
    info = {"campaign": spec.name, "point": point.params, "trial": trial_index, "trial_id": tid, "seed": seed}
    if vtk_dir is not None:
        if spec.model != "lbm-dem":
            raise CampaignError("--vtk", "VTK output needs model: lbm-dem")
        from solver import run_trial
        from .models.lbm_dem import build_scene
        from .vtk import VTKWriter
        scene = build_scene(spec, point.params)
        writer = VTKWriter(vtk_dir)
        result = run_trial(scene, seed, snapshot=(every, writer))
        info["vtk"] = str(writer.close())
        return result.as_record(), info
    return model.run(spec, point.params, seed), info
