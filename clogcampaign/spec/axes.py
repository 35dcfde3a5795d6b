"""The grid axes of a campaign: the paper's dimensionless groups and the physical knobs that can
replace them, their defaults (those of :class:`solver.Scene`), allowed ranges and exclusions, and
the models, fidelity tiers and hydrodynamic radii a campaign may name."""
from __future__ import annotations

import math

from solver.trial.run import Scene as _Scene


#: Grid axes: the paper's groups and the physical knobs (SI) that can replace them.
GROUP_AXES = ("w_d", "St", "Ad_w", "Ad_p", "mu", "phi")
KNOB_AXES = ("G", "A132", "A131", "d")
AXES = GROUP_AXES + KNOB_AXES

#: Values an axis takes when the grid does not name it: the solver's paper scene
#: (``solver.Scene``, §3–4), the one source of every default here.
AXIS_DEFAULTS = {k: getattr(_Scene, k) for k in ("w_d", "St", "Ad_w", "Ad_p", "mu")}

#: Allowed ranges: (low, high, low_inclusive, high_inclusive) and units.
AXIS_RANGES = {
    "w_d": (1.0, math.inf, False, False, "1"),
    "St": (0.0, math.inf, False, False, "1"),
    "Ad_w": (0.0, math.inf, True, False, "1"),
    "Ad_p": (0.0, math.inf, True, False, "1"),
    "mu": (0.0, math.inf, True, False, "1"),
    "phi": (0.0, 0.36, False, True, "1"),
    "G": (0.0, math.inf, False, False, "Pa m-1"),
    "A132": (0.0, math.inf, True, False, "J"),
    "A131": (0.0, math.inf, True, False, "J"),
    "d": (0.0, math.inf, False, False, "m"),
}

#: Pairs that describe the same physics twice (a knob fixes the group it replaces).
EXCLUSIVE = (("St", "G"), ("Ad_w", "A132"), ("Ad_p", "A131"))

MODELS = ("lbm-dem", "synthetic-logistic")

#: ``scene.fidelity``: a named tier of solver.fidelity.TIERS (it fixes the numerics) or custom.
FIDELITIES = ("paper", "standard", "screening", "custom")

#: ``scene.hydrodynamic_radius``: nominal (the paper's PSM sphere) or calibrated (mapped with
#: R + ΔR from clogcampaign/data/hydrodynamic_radius.json; only with fidelity: custom).
HYDRODYNAMIC_RADII = ("nominal", "calibrated")
#: ``scene.walls``: bounce_back (the paper's halfway bounce-back, w and a on whole nodes) or
#: subgrid (exact w and a, interpolated bounce-back; refused under fidelity: paper).
WALLS = ("bounce_back", "subgrid")

#: ``scene.psm_weighting`` and ``scene.solid_operator``: the PSM variant (the paper's B2 + nebb, or
#: B1 weighting B = ε, or the SC3 solid operator; only with fidelity: custom).
PSM_WEIGHTINGS = ("B2", "B1")
SOLID_OPERATORS = ("nebb", "sc3")


def _tiers() -> dict:
    from solver.fidelity import TIERS
    return TIERS


def range_text(axis: str) -> str:
    lo, hi, li, hi_inc, _ = AXIS_RANGES[axis]
    return f"{'[' if li else '('}{lo:g}, {hi:g}{']' if hi_inc else ')'}"


def in_range(axis: str, v: float) -> bool:
    lo, hi, li, hi_inc, _ = AXIS_RANGES[axis]
    return (v > lo or (li and v == lo)) and (v < hi or (hi_inc and v == hi))
