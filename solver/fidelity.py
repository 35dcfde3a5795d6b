"""Named fidelity tiers: the numerics (resolution, collision, τ, precision) a trial runs at.

The paper's tier is d/δx = 10, BGK τ = 1, double precision (Di Vaira et al. 2023, §2.3). The
cheaper tiers only coarsen the lattice (τ = 1 BGK keeps the PSM wall location and the
viscosity-dependent error of the paper; docs/design.md §4.1). Their measured error budget and cost come from
``clog bench accuracy`` (``clogcampaign/data/fidelity_budget.json``), not from this table.

Cost of a tier at a fixed physical scene (τ fixed, so δt ∝ δx²): nodes ∝ (d/δx)³ and steps per
unit physical time ∝ (d/δx)², so the LBM work scales as (d/δx)⁵ — see :func:`relative_cost`.
No I/O.
"""
from __future__ import annotations

from .errors import ParameterError

#: tier -> numerics. Keys are the scene fields a tier fixes.
TIERS: dict[str, dict] = {
    "paper": {"resolution": 10, "collision": "bgk", "tau": 1.0, "precision": "f64"},
    "standard": {"resolution": 8, "collision": "bgk", "tau": 1.0, "precision": "f64"},
    "screening": {"resolution": 6, "collision": "bgk", "tau": 1.0, "precision": "f64"},
}

#: The scene fields a tier sets (order used in messages and dataset attributes).
NUMERIC_FIELDS = ("resolution", "collision", "tau", "precision")


def tier_numerics(tier: str) -> dict:
    """The numerics of a named tier (a copy): ``{"resolution", "collision", "tau", "precision"}``.

    Raises :class:`ParameterError` naming ``fidelity`` and the allowed tiers for any other name."""
    if tier not in TIERS:
        raise ParameterError("fidelity", f"unknown tier {tier!r}; allowed: {', '.join(TIERS)}")
    return dict(TIERS[tier])


def tier_of(resolution: int, collision: str, tau: float, precision: str) -> str | None:
    """The named tier with exactly these numerics, or None (custom numerics)."""
    for name, num in TIERS.items():
        if (num["resolution"], num["collision"], num["tau"], num["precision"]) == \
                (int(resolution), str(collision), float(tau), str(precision)):
            return name
    return None


def relative_cost(tier: str, reference: str = "paper") -> float:
    """LBM work of ``tier`` relative to ``reference`` for the same physical scene and horizon at
    fixed τ: ((d/δx)_tier / (d/δx)_ref)⁵ (nodes ∝ res³, steps ∝ res² since δt = ν* δx²/ν).
    A scaling estimate, dimensionless; measured costs are in the fidelity budget."""
    r = tier_numerics(tier)["resolution"] / tier_numerics(reference)["resolution"]
    if tier_numerics(tier)["tau"] != tier_numerics(reference)["tau"]:
        raise ParameterError("tier", "relative_cost assumes both tiers share τ")
    return r ** 5
