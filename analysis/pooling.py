"""Whether the trials of several campaigns at one grid point can be read as one sample (a claim's
``pooled`` groups, :mod:`clogcampaign.claims`): the draws of one Bernoulli variable need one scene,
tier and model, and distinct seeds. Used by :func:`analysis.verdicts.eval_pooled_count_rule`."""
from __future__ import annotations

import numpy as np
import xarray as xr
import yaml


#: Campaign keys that name or size a campaign rather than set its scene (a pool may differ in them).
_NOT_SCENE = ("name", "description", "seed", "seeds", "trials", "grid")


def scene_identity(ds: xr.Dataset, sub: xr.Dataset) -> dict:
    """What must agree for the trials of two campaigns at one point to be draws of one Bernoulli
    variable: the model, tier and numerics, the scene departures and horizon, the campaign's
    scene settings (its YAML less name, seeds, trial count and grid) and every derived quantity of
    the point (St, δt, G, n_sub, the realised geometry, ...)."""
    a = ds.attrs
    ident = {k: str(a[k]) for k in sorted(a) if k.startswith("numerics_")
             or k in ("model", "fidelity", "reduced_scene_differs", "stop_D", "synthetic")}
    text = a.get("campaign_yaml")
    if text:
        spec = yaml.safe_load(str(text)) or {}
        ident.update({f"campaign.{k}": repr(v) for k, v in sorted(spec.items()) if k not in _NOT_SCENE})
    for name in sorted(v for v in sub.data_vars if str(v).startswith("derived_")):
        vals = np.unique(np.asarray(sub[name]).ravel())
        ident[str(name)] = ", ".join(f"{x:.10g}" if isinstance(x, (float, np.floating)) else str(x)
                                     for x in vals)
    return ident


def pool_obstacle(parts: list[tuple[str, xr.Dataset, xr.Dataset]]) -> str | None:
    """Why the (name, dataset, sub-dataset at the point) parts cannot be pooled, or None: their
    scenes differ (:func:`scene_identity`), or a seed recurs (the same trial twice is no new draw)."""
    (n0, ds0, sub0), rest = parts[0], parts[1:]
    ref = scene_identity(ds0, sub0)
    seeds = set(np.asarray(sub0["seed"]).ravel().tolist()) if "seed" in sub0 else set()
    for name, ds, sub in rest:
        other = scene_identity(ds, sub)
        diff = [k for k in sorted(set(ref) | set(other)) if ref.get(k) != other.get(k)]
        if diff:
            return f"{name} differs from {n0} in " + ", ".join(diff)
        mine = set(np.asarray(sub["seed"]).ravel().tolist()) if "seed" in sub else set()
        if seeds & mine:
            return f"{name} shares a seed with an earlier campaign of the pool"
        seeds |= mine
    return None
