"""``clog trial``: one trial of one campaign point, with the campaign's own seed for that trial."""
from __future__ import annotations

from .errors import CampaignError
from .expand import points, seed_key, trial_identity, trial_seed
from .models import get_model
from .spec import grid_values, load_campaign


def parse_assignments(spec, assignments, option: str = "--point") -> dict:
    """``AXIS=VALUE`` strings (repeatable ``--point``) as {axis: the grid value they name};
    a malformed string, an axis not in the grid or a value not on it is a CampaignError
    naming ``option``."""
    values = grid_values(spec)
    chosen = {}
    for a in assignments:
        if "=" not in a:
            raise CampaignError(option, f"{a!r} is not AXIS=VALUE")
        axis, _, val = a.partition("=")
        axis = axis.strip()
        if axis not in values:
            raise CampaignError(option, f"axis {axis!r} is not in the grid; grid axes: {', '.join(values)}")
        try:
            v = float(val)
        except ValueError:
            raise CampaignError(option, f"{axis}: {val!r} is not a number") from None
        match = [x for x in values[axis] if abs(x - v) <= 1e-9 * max(1.0, abs(x))]
        if not match:
            raise CampaignError(option, f"{axis}={v:g} is not a grid value; values: "
                                + ", ".join(f"{x:g}" for x in values[axis]))
        chosen[axis] = match[0]
    return chosen


def select_point(spec, assignments):
    chosen = parse_assignments(spec, assignments)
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


def parse_at_d(text: str | None) -> list[float] | None:
    """``--vtk-at-D``'s comma-separated D̄ values (≥ 0), or None when not given."""
    if text is None:
        return None
    try:
        vals = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise CampaignError("--vtk-at-D", f"{text!r} is not a comma-separated list of D̄ values, e.g. 60,78") from None
    if not vals or any(not (v >= 0.0) for v in vals):
        raise CampaignError("--vtk-at-D", f"{text!r}: give one or more D̄ values ≥ 0, e.g. 60,78")
    return vals


def run_single(file, assignments, trial_index, vtk_dir=None, every=1000, backend=None,
               particles=None, vtk_at_d=None):
    """One trial of a campaign point; ``backend`` (cpu/cuda) replaces the scene's for this run.

    Snapshots every ``every`` LBM steps go to ParaView files in ``vtk_dir`` (only the first at or
    after each D̄ of ``vtk_at_d`` when given) and to the particle series ``particles`` (netCDF,
    :mod:`clogcampaign.particle_series`), written when the trial ends."""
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
    if vtk_at_d is not None and vtk_dir is None:
        raise CampaignError("--vtk-at-D", "needs --vtk DIRECTORY (the moments it picks are VTK snapshots)")
    if vtk_dir is not None or particles is not None:
        if spec.model != "lbm-dem":
            raise CampaignError("--vtk" if vtk_dir is not None else "--particles",
                                "snapshot output needs model: lbm-dem")
        from solver import run_trial
        from .models.lbm_dem import build_scene
        from .particle_series import AtD, ParticleSeries, Tee
        from .provenance import code_version
        scene = build_scene(spec, point.params)
        vtk = series = None
        if vtk_dir is not None:
            from .vtk import VTKWriter
            vtk = VTKWriter(vtk_dir)
        if particles is not None:
            series = ParticleSeries(particles)
        fn = Tee(AtD(vtk, vtk_at_d) if vtk is not None and vtk_at_d else vtk, series)
        result = run_trial(scene, seed, snapshot=(every, fn))
        rec = result.as_record()
        if vtk is not None:
            info["vtk"] = str(vtk.close())
        if series is not None:
            import sys
            info["particles"] = str(series.close({
                "campaign": spec.name, "campaign_file": str(file), "trial": trial_index,
                "trial_id": tid, "seed": str(seed), "every_steps": int(every),
                "point": ", ".join(f"{k} {v:g}" for k, v in point.params.items()),
                "status": rec.get("status", ""), "clogged": int(bool(rec.get("clogged"))),
                "D_clog": float(rec.get("D_clog") or float("nan")),
                "code_version": code_version(),
                "command": "clog " + " ".join(sys.argv[1:]) if sys.argv else "clog trial"}))
        return rec, info
    return model.run(spec, point.params, seed), info
