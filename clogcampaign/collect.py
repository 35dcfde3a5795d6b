"""Collect a store's trial records into the campaign dataset (docs/dataset.md), xarray → netCDF4."""
from __future__ import annotations

import datetime as _dt
import json
import math
from pathlib import Path

import numpy as np
import xarray as xr

from .errors import CampaignError
from .expand import points as expand_points, seed_key, trial_identity, trial_seed
from .models import get_model
from .provenance import code_version
from .spec import (AXIS_RANGES, CampaignSpec, dim_name, dims, grid_values, is_adaptive,
                   scene_differences, text_hash)
from .store import Store

_SCALARS = {  # name: (dtype, fill, units, long_name)
    "t_clog": ("f8", math.nan, "s", "physical time at clog"),
    "D_clog": ("f8", math.nan, "1", "dimensionless distance D at clog (eq. 3.1)"),
    "D_end": ("f8", math.nan, "1", "dimensionless distance D reached at the end of the trial"),
    "t_end": ("f8", math.nan, "s", "physical time at the end of the trial"),
    "wall_time": ("f8", math.nan, "s", "wall-clock time of the trial"),
    "phi_achieved": ("f8", math.nan, "1", "solid fraction achieved in the injection region"),
    "n_sub": ("i4", -1, "1", "DEM sub-steps per LBM step"),
    "arch_n": ("i4", -1, "1", "particles in the arch at clog (shortest wall-to-wall contact chain "
                              "of stationary particles); 0 none found, -1 not clogged or not recorded"),
    "arches_formed": ("i4", -1, "1", "spanning arches of stationary particles seen to form during "
                                     "the trial (the arch timeline); -1 not recorded"),
    "arches_broken": ("i4", -1, "1", "of those, arches seen to break; -1 not recorded"),
    "arches_broke_at_coulomb_limit": ("i4", -1, "1", "broken arches whose chain had a contact at "
                                                     "the Coulomb limit when last seen; -1 not recorded"),
    "arches_broke_in_place": ("i4", -1, "1", "broken arches whose chain positions were all still "
                                             "occupied (within 0.25 d) at the break: not failed; "
                                             "-1 not recorded"),
    "arch_lifetime_D_median": ("f8", math.nan, "1", "median lifetime of the broken arches (D)"),
    "arches_standing_formed": ("i4", -1, "1", "standing arches formed (an arch stands through "
                                              "in-place breaks until a particle moves away); -1 "
                                              "not recorded"),
    "arches_standing_failed": ("i4", -1, "1", "of those, the ones that failed (a chain particle "
                                              "moved away) before the end; -1 not recorded"),
    "arch_standing_lifetime_D_median": ("f8", math.nan, "1", "median lifetime (D) of the standing "
                                                             "arches that failed; NaN none or not "
                                                             "recorded"),
    "arch_span_cover_max": ("f8", math.nan, "1", "largest fraction of the span that the arches at "
                                                 "one place covered at one observation; NaN not "
                                                 "recorded"),
    "rho_dev_max": ("f8", math.nan, "1", "largest |rho - 1| at a fluid node over the trial's "
                                         "health series (lattice units); NaN not recorded"),
    "mach_max": ("f8", math.nan, "1", "largest fluid lattice Mach number over the health series; "
                                      "NaN not recorded"),
    "overlap_max_d": ("f8", math.nan, "1", "largest particle-particle or particle-wall overlap "
                                           "over the health series, in d; NaN not recorded"),
    "particle_v_max": ("f8", math.nan, "m s-1", "largest particle speed over the trial (every "
                                                "step); NaN not recorded"),
    "rho_dev_free_max": ("f8", math.nan, "1", "largest |rho - 1| over the health series at nodes "
                                              "no particle covers fully (B < 1); NaN not recorded"),
    "rho_int_moving_max": ("f8", math.nan, "1", "largest |rho_int - 1| over the health series of "
                                                "a moving particle's interior mean density; NaN "
                                                "not recorded or none"),
}
_SERIES = {"D": ("ts_D", "1", "D at sample"), "t": ("ts_t", "s", "time at sample"),
           "exits": ("ts_exits", "1", "cumulative particle exits"),
           "v": ("ts_v", "m s-1", "mean velocity of moving particles")}
#: the trial record's health series (solver.trial.run.HEALTH_COLUMNS), on dimension health_sample
_HEALTH = {"t": ("hs_t", "s", "time of the health check"),
           "rho_dev_max": ("hs_rho_dev_max", "1", "largest |rho - 1| at a fluid node (lattice units)"),
           "mach_max": ("hs_mach_max", "1", "fluid lattice Mach number"),
           "overlap_max_d": ("hs_overlap_max_d", "1", "largest particle overlap, in d"),
           "mass_drift": ("hs_mass_drift", "1", "relative fluid mass drift"),
           "particle_v_max": ("hs_particle_v_max", "m s-1",
                              "largest particle speed since the previous row"),
           "rho_dev_free_max": ("hs_rho_dev_free_max", "1",
                                "largest |rho - 1| at a node no particle covers fully (B < 1)"),
           "rho_int_moving_max": ("hs_rho_int_moving_max", "1",
                                  "largest |rho_int - 1| of a moving particle's interior mean density")}


#: Measured error budget and cost per tier, written from ``clog bench accuracy`` (issue 7).
BUDGET_PATH = Path(__file__).with_name("data") / "fidelity_budget.json"
NOT_MEASURED = "not measured"


def _series_vars(rows: dict, columns: dict, shape: tuple, dims: list) -> dict:
    """Per-trial series {index: {key: list}} as variables {name: (dims, array, attrs)} on a last
    dimension as long as the longest, NaN-padded; none when no trial has one."""
    n = max((len(v) for ser in rows.values() for v in ser.values()), default=0)
    out = {}
    if not n:
        return out
    for key, (var, units, ln) in columns.items():
        arr = np.full(shape + (n,), np.nan)
        for ix, ser in rows.items():
            v = np.asarray(ser.get(key, []), dtype=float)
            arr[ix + (slice(0, len(v)),)] = v
        out[var] = (dims, arr, {"long_name": ln, "units": units})
    return out


def load_budget(path: Path | None = None) -> dict | None:
    """The fidelity budget file's contents ({tier: {...}}), or None when it is absent."""
    p = BUDGET_PATH if path is None else Path(path)
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        return None
    return data if isinstance(data, dict) else None


def fidelity_attrs(spec: CampaignSpec, budget_path: Path | None = None) -> dict:
    """Dataset attributes of the scene's numerics and of its tier's measured error budget and cost
    (``fidelity_budget``: the tier's budget entry as JSON text, or "not measured"). Numbers come
    from the budget file only; none is made up here."""
    sc = spec.scene
    if spec.model == "synthetic-logistic":  # a statistical model: no lattice, no numerics
        return {"fidelity_budget": "not applicable (synthetic model)"}
    out = {"numerics_resolution": int(sc.resolution), "numerics_collision": str(sc.collision),
           "numerics_tau": float(sc.tau), "numerics_precision": str(sc.precision),
           "numerics_backend": str(sc.backend),
           "numerics_hydrodynamic_radius": str(sc.hydrodynamic_radius),
           "numerics_walls": str(sc.walls),
           "numerics_psm_weighting": str(sc.psm_weighting),
           "numerics_solid_operator": str(sc.solid_operator)}
    if sc.hydrodynamic_radius == "calibrated" and spec.model != "synthetic-logistic":
        from .hydro_radius import radius_offset
        out["numerics_radius_offset_lu"] = radius_offset(sc.resolution, sc.collision, sc.tau)
    budget = load_budget(budget_path)
    entry = budget.get(sc.fidelity) if budget is not None else None
    if entry is None:
        why = ("custom numerics have no tier budget" if sc.fidelity == "custom"
               else f"no {BUDGET_PATH.name}" if budget is None else f"tier {sc.fidelity} not in the budget")
        out["fidelity_budget"] = f"{NOT_MEASURED} ({why})"
        return out
    mismatch = [k for k in ("resolution", "collision", "tau", "precision")
                if k in entry and entry[k] != getattr(sc, k)]
    if mismatch:
        out["fidelity_budget"] = (f"{NOT_MEASURED} (the budget's {sc.fidelity} entry has other "
                                  f"numerics: {', '.join(f'{k}={entry[k]!r}' for k in mismatch)})")
        return out
    out["fidelity_budget"] = json.dumps(entry, sort_keys=True)
    for key in ("seconds_per_step", "projected_trial_hours"):
        if isinstance(entry.get(key), (int, float)):
            out[f"fidelity_{key}"] = float(entry[key])
    return out


def _grid_layout(spec: CampaignSpec) -> dict:
    """Where each trial of a grid campaign goes: every grid point × ``trials``."""
    values = grid_values(spec)
    groups = dims(spec)
    pts = expand_points(spec)
    shape = tuple(len(values[g[0]]) for g in groups) + (spec.trials,)
    ids, seed_of = {}, {}
    for p in pts:
        for t in range(spec.trials):
            tid = trial_identity(spec, p, t)
            ids[tid] = p.index + (t,)
            seed_of[tid] = trial_seed(spec.seed, seed_key(spec, p, t, tid))   # as clog run's
    return {"values": values, "groups": groups, "points": pts, "shape": shape, "ids": ids,
            "seeds": seed_of, "unused": None, "attrs": {"trials": int(spec.trials)}}


def _adaptive_layout(spec: CampaignSpec, store: Store) -> dict:
    """Where each trial of an adaptive campaign goes: the φ̄ dimension holds the φ̄ values the
    rounds chose (any combination), ``trial`` the trials at that φ̄ in the order they were planned;
    cells no trial was planned for are ``unused``."""
    from .expand import Point
    from .sampling import RecordLookup, campaign_states
    values = dict(grid_values(spec))
    groups = list(dims(spec))
    states = campaign_states(spec, RecordLookup(store, move=False))
    phis = sorted({t.point.params["phi"] for s in states for t in s.planned()})
    values["phi"] = phis
    groups.append(("phi",))
    where: dict = {}
    ids, seed_of = {}, {}
    for s in states:
        for t in s.planned():
            cell = s.comb.index + (phis.index(t.point.params["phi"]),)
            k = where[cell] = where.get(cell, -1) + 1
            ids[t.trial_id] = cell + (k,)
            seed_of[t.trial_id] = t.seed
    n_trial = max(where.values(), default=-1) + 1
    shape = tuple(len(values[g[0]]) for g in groups) + (max(n_trial, 1),)
    unused = np.ones(shape, bool)
    for ix in ids.values():
        unused[ix] = False
    pts = [Point(params=dict(s.comb.params, phi=ph), index=s.comb.index + (i,))
           for s in states for i, ph in enumerate(phis)]
    sm = spec.sampling
    rounds = "; ".join(
        (", ".join(f"{a}={s.comb.params[a]:g}" for g in dims(spec) for a in g) or "all")
        + f": {len(s.rounds)} round(s), {sum(t.trial_id in s.records for t in s.planned())} "
        f"finished, {s.stopped or 'running'}" for s in states)
    attrs = {"trials": int(sm.budget), "sampling": "adaptive", "sampling_budget": int(sm.budget),
             "sampling_batch": int(sm.batch),
             "sampling_phi": f"{sm.phi.start:g}:{sm.phi.stop:g}:{sm.phi.step:g}",
             "sampling_target_width": float(sm.target_width) if sm.target_width else 0.0,
             "sampling_rounds": rounds}
    return {"values": values, "groups": groups, "points": pts, "shape": shape, "ids": ids,
            "seeds": seed_of, "unused": unused, "attrs": attrs}


def build_dataset(spec: CampaignSpec, text: str, store: Store) -> xr.Dataset:
    lay = _adaptive_layout(spec, store) if is_adaptive(spec) else _grid_layout(spec)
    values, groups, pts, shape = lay["values"], lay["groups"], lay["points"], lay["shape"]
    names = [dim_name(g) for g in groups]
    model = get_model(spec.model)

    status = np.full(shape, "pending", dtype=object)
    if lay["unused"] is not None:
        status[lay["unused"]] = "unused"
    reason = np.full(shape, "", dtype=object)
    tid_arr = np.full(shape, "", dtype=object)
    clogged = np.zeros(shape, dtype=bool)
    seeds = np.zeros(shape, dtype=np.uint64)
    scal = {k: np.full(shape, fill, dtype=dt) for k, (dt, fill, _, _) in _SCALARS.items()}
    series_rows: dict = {}
    health_rows: dict = {}
    ids = lay["ids"]
    for tid, ix in ids.items():
        tid_arr[ix] = tid
        seeds[ix] = lay["seeds"][tid]
    corrupt: list = []
    records = store.finished(list(ids), on_corrupt=lambda tid, path: corrupt.append(str(path)))
    for tid, rec in records.items():
        ix = ids[tid]
        status[ix] = rec.get("status", "failed")
        reason[ix] = rec.get("failure_reason", "") or ""
        if status[ix] == "done":
            clogged[ix] = bool(rec.get("clogged", False))
        for k in _SCALARS:
            v = rec.get(k)
            if v is not None and not (isinstance(v, float) and math.isnan(v)):
                scal[k][ix] = v
        if rec.get("series"):
            series_rows[ix] = rec["series"]
        if rec.get("health") and rec["health"].get("t"):
            health_rows[ix] = rec["health"]

    full_dims = names + ["trial"]
    data_vars = {
        "clogged": (full_dims, clogged, {"long_name": "channel clogged (Bernoulli outcome)", "units": "1"}),
        "status": (full_dims, status.astype(str), {"long_name": "trial status: done, failed or pending"
                                                   + (", or unused (no trial planned there)"
                                                      if lay["unused"] is not None else ""),
                                                   "units": ""}),
        "failure_reason": (full_dims, reason.astype(str), {"long_name": "diagnosis of a failed trial",
                                                           "units": ""}),
        "trial_id": (full_dims, tid_arr.astype(str), {"long_name": "content hash identifying the trial",
                                                      "units": ""}),
        "seed": (full_dims, seeds, {"long_name": "trial seed (numpy SeedSequence)", "units": "1"}),
    }
    for k, (_, _, units, ln) in _SCALARS.items():
        data_vars[k] = (full_dims, scal[k], {"long_name": ln, "units": units})
    data_vars.update(_series_vars(series_rows, _SERIES, shape, full_dims + ["sample"]))
    data_vars.update(_series_vars(health_rows, _HEALTH, shape, full_dims + ["health_sample"]))

    # derived parameters of each grid point (dims = grid dims only)
    derived_rows = {p.index: model.derive(spec, p.params) for p in pts}
    keys = sorted({k for row in derived_rows.values() for k in row})
    for k in keys:
        is_text = any(isinstance(row.get(k), str) for row in derived_rows.values())
        arr = np.full(shape[:-1], "", dtype=object) if is_text else np.full(shape[:-1], np.nan)
        for ix, row in derived_rows.items():
            arr[ix] = row.get(k, "" if is_text else np.nan)
        if is_text:
            arr = arr.astype(str)
        data_vars[f"derived_{k}"] = (names, arr, {"long_name": f"derived parameter {k}",
                                                  "units": _derived_units(k)})

    coords = {"trial": ("trial", np.arange(shape[-1]), {"long_name": "trial index", "units": "1"})}
    for g, name in zip(groups, names):
        if len(g) == 1:
            coords[name] = (name, np.asarray(values[name], dtype=float),
                            {"long_name": g[0], "units": AXIS_RANGES[g[0]][4]})
        else:
            coords[name] = (name, np.arange(len(values[g[0]])), {"long_name": "zip index of " + ", ".join(g),
                                                                  "units": "1"})
            for axis in g:
                coords[axis] = (name, np.asarray(values[axis], dtype=float),
                                {"long_name": axis, "units": AXIS_RANGES[axis][4]})
    synthetic = spec.model == "synthetic-logistic"
    fidelity = "synthetic" if synthetic else spec.scene.fidelity
    differs = scene_differences(spec.scene)
    labels = ([] if fidelity == "paper" else [f"{fidelity} fidelity"]) + (["reduced scene"] if differs else [])
    title = f"clogcampaign {spec.name}" + (" (SYNTHETIC: statistical model, not a simulation)" if synthetic
                                           else f" ({', '.join(labels)})" if labels else "")
    attrs = {
        "Conventions": "CF-1.8", "title": title, "model": spec.model,
        "synthetic": "yes" if synthetic else "no", "fidelity": fidelity,
        "reduced_scene": "yes" if differs else "no",
        "reduced_scene_differs": "; ".join(differs) if differs else "none (the paper's scene)",
        **fidelity_attrs(spec),
        "campaign_name": spec.name, "campaign_hash": text_hash(text), "campaign_yaml": text,
        "code_version": code_version(),
        "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "stop_D": float(spec.scene.stop_D), **lay["attrs"],
        "zip_dims": ",".join(n for g, n in zip(groups, names) if len(g) > 1),
        "description": spec.description,
        "corrupt_records": len(corrupt),
        "corrupt_records_note": (f"{len(corrupt)} truncated or altered trial record(s) moved aside "
                                 f"({', '.join(corrupt)}); their trials are pending a rerun"
                                 if corrupt else "none"),
        "source": "clogcampaign (Di Vaira et al., J. Fluid Mech. 2023 method)",
    }
    return xr.Dataset(data_vars=data_vars, coords=coords, attrs=attrs)


def _derived_units(k: str) -> str:
    if k.endswith("_si"):
        return {"v_mean_si": "m s-1", "G_si": "Pa m-1", "dt_si": "s", "dx_si": "m", "d_si": "m",
                "w_si": "m"}.get(k, "SI") if not k.startswith("F_a") else "N"
    if k in ("A132", "A131"):
        return "J"
    return "1"


def write_dataset(ds: xr.Dataset, path) -> None:
    """Write atomically: to a temp file in the same directory, then rename."""
    import os
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    enc = {v: {"zlib": True, "complevel": 4} for v in ds.data_vars if ds[v].dtype.kind in "fiub"}
    ds.to_netcdf(tmp, engine="netcdf4", format="NETCDF4", encoding=enc)
    with open(tmp, "rb") as fh:
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def collect(spec: CampaignSpec, text: str, store: Store):
    """Build the dataset from the store's records and write ``dataset.nc``.

    A store in which no trial has finished (done or failed) is refused with a CampaignError and
    nothing is written: an all-pending dataset would only be analysed into empty fits.
    """
    ds = build_dataset(spec, text, store)
    if not ds["status"].isin(["done", "failed"]).any():
        raise CampaignError("DIR", f"{store.root}: no trial has finished yet "
                            f"({ds['status'].size} pending); nothing to collect — run `clog run` first")
    write_dataset(ds, store.root / "dataset.nc")
    return ds
