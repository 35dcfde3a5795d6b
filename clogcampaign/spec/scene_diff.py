"""What a campaign's scene changes from the paper's scene, and the hash of a campaign's text."""
from __future__ import annotations

import hashlib

from .models import SceneSpec


def text_hash(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _flat(d: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(_flat(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


#: scene keys whose default is the project's choice because the paper does not give the value
#: (docs/design.md §3: the ridges' streamwise length and profile; §8: the pressure-gradient force
#: on particles and the injected particles' velocity; §5: the clog criterion's window); a difference there reads "project default", not "paper"
NOT_GIVEN_BY_PAPER = frozenset({"ridge.length_d", "ridge.profile", "pressure_force",
                                "inject_velocity", "clog_window_d"})


def scene_differences(scene: SceneSpec) -> list[str]:
    """The scene keys (geometry, stop_D, constants; not the tier's numerics) whose values differ
    from the paper's scene (the SceneSpec defaults), as ``"key=value (paper value)"``, or
    ``"key=value (project default value; not given by the paper)"`` for
    :data:`NOT_GIVEN_BY_PAPER`. An empty list means the full paper scene; otherwise the scene is
    *reduced*."""
    skip = {"fidelity", "resolution", "collision", "tau", "precision", "backend", "hydrodynamic_radius",
            "walls", "psm_weighting", "solid_operator", "mapping", "n_sub_min"}
    paper = _flat(SceneSpec().model_dump())
    mine = _flat(scene.model_dump())
    return [f"{k}={mine[k]!r} (project default {paper[k]!r}; not given by the paper)"
            if k in NOT_GIVEN_BY_PAPER else f"{k}={mine[k]!r} (paper {paper[k]!r})"
            for k in paper if k not in skip and mine[k] != paper[k]]
