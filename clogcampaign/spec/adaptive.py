"""Adaptive φ̄ sampling in a campaign spec: whether a campaign is adaptive, the φ̄ values it may
choose, and the checks of its ``sampling:`` keys against the mode."""
from __future__ import annotations

import math

from .models import CampaignSpec, RangeStep, SAMPLING_MODES
from .axes import in_range, range_text


def is_adaptive(spec: CampaignSpec) -> bool:
    return spec.sampling.mode == "adaptive"


def allowed_phis(spec: CampaignSpec) -> list[float]:
    """The φ̄ values an adaptive campaign may run (``sampling.phi``)."""
    ph = spec.sampling.phi
    return RangeStep(start=ph.start, stop=ph.stop, step=ph.step).values()


def _sampling_checks(spec: CampaignSpec, fail) -> None:
    s = spec.sampling
    extra = [k for k in ("budget", "batch", "phi", "target_width") if getattr(s, k) is not None]
    if s.mode == "grid":
        if extra:
            fail(("sampling", extra[0]), "is only allowed with mode: adaptive (allowed modes: "
                 + ", ".join(SAMPLING_MODES) + ")")
        if spec.trials is None:
            fail(("trials",), "required key is missing")
        return
    for key in ("budget", "batch", "phi"):
        if getattr(s, key) is None:
            fail(("sampling", key), "required with mode: adaptive")
    if s.batch > s.budget:
        fail(("sampling", "batch"), f"batch {s.batch} exceeds budget {s.budget}")
    for key in ("start", "stop"):
        v = getattr(s.phi, key)
        if not math.isfinite(v) or not in_range("phi", v):
            fail(("sampling", "phi", key), f"value {v:g} out of range; allowed {range_text('phi')}")
    if s.phi.start >= s.phi.stop:
        fail(("sampling", "phi"), f"start {s.phi.start:g} must be below stop {s.phi.stop:g}")
    if (s.phi.stop - s.phi.start) / s.phi.step > 10_000:
        fail(("sampling", "phi", "step"), "more than 10000 allowed φ̄ values")
    if "phi" in spec.grid:
        fail(("grid", "phi"), "mode: adaptive chooses φ̄ from sampling.phi; remove grid.phi")
    if spec.trials is not None:
        fail(("trials",), "mode: adaptive sets the trials by sampling.budget and batch; remove "
             "trials")
