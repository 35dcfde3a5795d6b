"""Expansion of a campaign into grid points and seeded trials, and trial identity.

A trial's identity is a content hash of (model, scene, synthetic block, parameter point, trial
index); its seed comes from ``numpy.random.SeedSequence(campaign seed, spawn_key=identity words)``.
Neither depends on execution order, worker count or resumption.
"""
from __future__ import annotations

import hashlib
import itertools
import json
from dataclasses import dataclass

import numpy as np

from .spec import AXIS_DEFAULTS, CampaignSpec, EXCLUSIVE, dim_name, dims, grid_values


@dataclass(frozen=True)
class Point:
    """One grid point: the full parameter dict plus its index along each dataset dimension."""

    params: dict          # axis -> value, every axis the model needs (defaults filled in)
    index: tuple          # index along each dimension of ``dims(spec)``

    def key(self) -> str:
        return canonical_json(self.params)


@dataclass(frozen=True)
class PlannedTrial:
    """One Bernoulli trial of the campaign as planned: its point, index, identity and seed (the
    solver's running trial is ``solver.trial.run.Trial``)."""

    point: Point
    trial: int            # index 0..trials-1
    trial_id: str         # content hash (hex)
    seed: int             # uint64 seed derived from SeedSequence


def canonical_json(obj) -> str:
    """Deterministic JSON (sorted keys, floats via repr) used for hashing."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), default=float)


def points(spec: CampaignSpec) -> list[Point]:
    """All grid points in C order over the dataset dimensions."""
    values = grid_values(spec)
    ds = dims(spec)
    ranges = [range(len(values[g[0]])) for g in ds]
    out = []
    for idx in itertools.product(*ranges):
        params = {}
        for group, i in zip(ds, idx):
            for axis in group:
                params[axis] = values[axis][i]
        for axis, default in AXIS_DEFAULTS.items():
            replaced_by = [b for a, b in EXCLUSIVE if a == axis]
            if axis not in params and not any(b in params for b in replaced_by):
                params[axis] = default
        out.append(Point(params=params, index=tuple(idx)))
    return out


#: Scene keys added after campaigns were first stored, with their defaults. A key at its default
#: is left out of the trial identity, so the identities and seeds of stored campaigns (committed
#: records under records/) stay what they were; a key set to anything else enters the identity.
LATE_SCENE_KEYS = {"hydrodynamic_radius": "nominal", "walls": "bounce_back", "psm_weighting": "B2",
                   "solid_operator": "nebb", "backend": "cpu", "pressure_force": True,
                   "mapping": "linear", "inject_velocity": "fluid", "clog_window_d": 20.0,
                   "n_sub_min": 1}


def scene_identity(spec: CampaignSpec) -> dict:
    """The scene as it enters a trial's identity (all keys, less :data:`LATE_SCENE_KEYS` at
    their defaults)."""
    scene = spec.scene.model_dump(mode="json")
    for key, default in LATE_SCENE_KEYS.items():
        if scene.get(key) == default:
            del scene[key]
    return scene


def identity_payload(spec: CampaignSpec, point: Point, trial: int) -> dict:
    scene = scene_identity(spec)
    return {
        "model": spec.model,
        "scene": scene,
        "synthetic": spec.synthetic.model_dump(mode="json") if spec.synthetic else None,
        "point": point.params,
        "trial": trial,
    }


def trial_identity(spec: CampaignSpec, point: Point, trial: int) -> str:
    return hashlib.sha256(canonical_json(identity_payload(spec, point, trial)).encode()).hexdigest()


def trial_seed(campaign_seed: int, trial_id: str) -> int:
    """uint64 seed from SeedSequence(campaign seed, spawn key = first 128 bits of the identity)."""
    words = tuple(int(trial_id[i:i + 8], 16) for i in range(0, 32, 8))
    ss = np.random.SeedSequence(campaign_seed, spawn_key=words)
    return int(ss.generate_state(1, dtype=np.uint64)[0])


def seed_key(spec: CampaignSpec, point: Point, trial: int, trial_id: str) -> str:
    """The hex key a trial's seed derives from: its identity (``seeds: trial``), or the hash of
    (model, point, trial index) alone (``seeds: point``: independent of the scene)."""
    if spec.seeds == "point":
        payload = {"model": spec.model, "point": point.params, "trial": trial}
        return hashlib.sha256(canonical_json(payload).encode()).hexdigest()
    return trial_id


def trials(spec: CampaignSpec) -> list[PlannedTrial]:
    """Every trial of the campaign, point-major."""
    out = []
    for p in points(spec):
        for t in range(spec.trials):
            tid = trial_identity(spec, p, t)
            seed = trial_seed(spec.seed, seed_key(spec, p, t, tid))
            out.append(PlannedTrial(point=p, trial=t, trial_id=tid, seed=seed))
    return out


def dim_names(spec: CampaignSpec) -> list[str]:
    return [dim_name(g) for g in dims(spec)]
