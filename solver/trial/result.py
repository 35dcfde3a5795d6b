"""The outcome of one trial (:class:`TrialResult`) and its store record. Split from
:mod:`solver.trial.run`, which re-exports it."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

#: Health-series columns whose largest finite value over the trial is also a record scalar
#: (docs/dataset.md); NaN when the series is empty (trials from before it) or holds no number
HEALTH_MAXIMA = ("rho_dev_max", "mach_max", "overlap_max_d", "particle_v_max", "rho_dev_free_max",
                 "rho_int_moving_max")


def _finite_max(values) -> float:
    a = np.asarray(values, dtype=np.float64)
    a = a[np.isfinite(a)]
    return float(a.max()) if a.size else float("nan")


# ---------------------------------------------------------------------------------------------
# result
# ---------------------------------------------------------------------------------------------
@dataclass
class TrialResult:
    """Outcome of one trial (SI units: s, m s⁻¹). ``status`` "done" or "failed"; ``clogged``
    meaningful only when done; ``failure_reason`` the diagnosis of a failed trial."""

    status: str
    clogged: bool
    failure_reason: str
    t_clog: float
    D_clog: float
    t_end: float
    D_end: float
    phi_achieved: float
    phi_target: float
    n_sub: int
    n_sub_reason: str
    steps: int
    n_injected: int
    n_exits: int
    n_present_end: int
    series: dict
    exit_times: list
    wall_time: float
    derived: dict
    injection: dict
    scene: dict
    seed: int
    provenance: dict
    arch: dict = field(default_factory=dict)   # solver.trial.arch census at clog ({} otherwise)
    arches: dict = field(default_factory=dict)  # solver.trial.arch_track timeline summary
    health: dict = field(default_factory=dict)  # solver.trial.run.HEALTH_COLUMNS → lists

    @property
    def outcome(self) -> str:
        """"clogged", "not_clogged" or "failed"."""
        if self.status != "done":
            return "failed"
        return "clogged" if self.clogged else "not_clogged"

    def as_record(self) -> dict:
        """The trial record (JSON-ready plain types) for the campaign store."""
        rec = {
            "status": self.status, "clogged": bool(self.clogged) if self.status == "done" else False,
            "outcome": self.outcome, "failure_reason": self.failure_reason,
            "t_clog": float(self.t_clog), "D_clog": float(self.D_clog),
            "t_end": float(self.t_end), "D_end": float(self.D_end),
            "phi_achieved": float(self.phi_achieved), "phi_target": float(self.phi_target),
            "n_sub": int(self.n_sub), "n_sub_reason": self.n_sub_reason, "steps": int(self.steps),
            "n_injected": int(self.n_injected), "n_exits": int(self.n_exits),
            "n_present_end": int(self.n_present_end),
            "series": {k: [float(x) for x in v] for k, v in self.series.items()},
            "exit_times": [float(x) for x in self.exit_times],
            "wall_time": float(self.wall_time),
            "derived": {k: (float(v) if isinstance(v, (float, np.floating)) else
                            int(v) if isinstance(v, (int, np.integer)) else str(v))
                        for k, v in self.derived.items()},
            "injection": self.injection, "scene": self.scene, "seed": int(self.seed),
            "provenance": self.provenance,
            "arch_n": int(self.arch["n"]) if self.arch else -1, "arch": self.arch,
            "arches": self.arches,
            "arches_formed": int(self.arches["formed"]) if self.arches else -1,
            "arches_broken": int(self.arches["broken"]) if self.arches else -1,
            "arches_broke_at_coulomb_limit":
                int(self.arches["broke_at_coulomb_limit"]) if self.arches else -1,
            "arches_broke_in_place":
                int(self.arches.get("broke_in_place", -1)) if self.arches else -1,
            "arch_lifetime_D_median":
                float(self.arches["lifetime_D_median"]) if self.arches else float("nan"),
            "arch_span_cover_max":
                float(self.arches.get("span_cover_max", float("nan"))) if self.arches else float("nan"),
            "arches_standing_formed":
                int(self.arches.get("standing_formed", -1)) if self.arches else -1,
            "arches_standing_failed":
                int(self.arches.get("standing_failed", -1)) if self.arches else -1,
            "arch_standing_lifetime_D_median":
                float(self.arches.get("standing_lifetime_D_median", float("nan"))) if self.arches
                else float("nan"),
            "health": {k: [float(x) for x in v] for k, v in self.health.items()},
        }
        for k in HEALTH_MAXIMA:
            rec[k] = _finite_max(self.health.get(k, ()))
        return rec
