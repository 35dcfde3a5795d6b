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


def scene_differences(scene: SceneSpec) -> list[str]:
    """The scene keys (geometry, stop_D, constants; not the tier's numerics) whose values differ
    from the paper's scene (the SceneSpec defaults), as ``"key=value (paper value)"``.
    An empty list means the full paper scene; otherwise the scene is *reduced*."""
    skip = {"fidelity", "resolution", "collision", "tau", "precision", "backend", "hydrodynamic_radius",
            "walls", "psm_weighting", "solid_operator"}
    paper = _flat(SceneSpec().model_dump())
    mine = _flat(scene.model_dump())
    return [f"{k}={mine[k]!r} (paper {paper[k]!r})" for k in paper
            if k not in skip and mine[k] != paper[k]]
