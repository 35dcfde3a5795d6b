"""The stability suite's instruments: its bounds, the record builder, the monitored coupled trial
(:func:`_run_monitored`, see the package docstring), and the records of a trial outcome and of a
refusal."""
from __future__ import annotations

import math
import time

import numpy as np

from solver.trial.run import Scene, Trial
from solver.trial import health as _health
from solver.errors import ParameterError
from ..registry import Record as _Record


GROUP = "stability"
OVERLAP_MAX_D = _health.OVERLAP_MAX_D          # 5 % of d
FLUID_ENERGY_GROWTH_MAX = 1.5                   # E_fluid(t) / E_fluid(0)
PARTICLE_SPEED_MAX = 2.0 * 1.5                  # × ⟨v⟩ (twice the Poiseuille peak)

WELL_EDGE_SIGMA = 2.4                           # wall gap / σ beyond which a particle left the well
# reduced test cell shared by most trial cases (coarse resolution, small h/d and l/d)
REDUCED = dict(resolution=5, h_d=4.0, l_d=10.0, health_every=20)


def _clean(x):
    if isinstance(x, dict):
        return {str(k): _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    if isinstance(x, (np.floating, float)):
        return float(x)
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


def Record(name, value, reference, tolerance, units, passed, details=None):
    return _Record(f"stability_{name}", GROUP, float(value), float(reference), float(tolerance),
                   units, bool(passed), _clean(details or {}))


# ---------------------------------------------------------------------------------------------
# monitored coupled trial
# ---------------------------------------------------------------------------------------------


class _MonitoredTrial(Trial):
    """A Trial whose full health check also records the stability measures (module docstring)."""

    def __init__(self, scene, seed):
        super().__init__(scene, seed)
        self.mon = {"checks": 0, "mass_drift_max": 0.0, "overlap_pair_max_d": 0.0,
                    "overlap_wall_max_d": 0.0, "fluid_energy0": math.nan,
                    "fluid_energy_ratio_max": 0.0, "particle_speed_max": 0.0,
                    "n_present_max": 0, "watch_gap_sigma_min": math.inf,
                    "watch_gap_sigma_max": 0.0}
        self.watch = 0                  # the first `watch` particles: wall gap tracked

    def _measure(self):
        fl = self.system.fluid
        rho, u = fl.fields()
        fluidm = fl.solid == 0
        e = 0.5 * float(np.sum((rho * (u * u).sum(0))[fluidm]))
        m = self.mon
        if not math.isfinite(m["fluid_energy0"]):
            m["fluid_energy0"] = e
        if m["fluid_energy0"] > 0:
            m["fluid_energy_ratio_max"] = max(m["fluid_energy_ratio_max"], e / m["fluid_energy0"])
        if self.mass0 is not None:
            m["mass_drift_max"] = max(m["mass_drift_max"], abs(fl.total_mass() / self.mass0 - 1.0))
        s, live = self._live()
        m["n_present_max"] = max(m["n_present_max"], int(len(live)))
        if len(live):
            pp, _, pw, _ = _health.max_overlaps(s.position[live], self.R, self.region.h, 0.0,
                                                self.x_hi, self.obstacles_si)
            m["overlap_pair_max_d"] = max(m["overlap_pair_max_d"], pp / self.d)
            m["overlap_wall_max_d"] = max(m["overlap_wall_max_d"], pw / self.d)
            vmax = float(np.sqrt((s.velocity[live] ** 2).sum(1)).max())
            m["particle_speed_max"] = max(m["particle_speed_max"], vmax)
        if self.watch:
            k = min(self.watch, s.n)
            x = s.position[:k, 0]
            gap = np.minimum(x - self.R, self.x_hi - x - self.R) / self.scene.dlvo.sigma
            gap = gap[s.alive[:k] > 0]
            if len(gap):
                m["watch_gap_sigma_min"] = min(m["watch_gap_sigma_min"], float(gap.min()))
                m["watch_gap_sigma_max"] = max(m["watch_gap_sigma_max"], float(gap.max()))
        m["checks"] += 1

    def _full_check(self):
        super()._full_check()           # raises _Failed on a broken state: measure only sane ones
        self._measure()


def _run_monitored(scene: Scene, seed: int, steps: int, prepare=None) -> dict:
    """Run ``scene`` for ``steps`` LBM steps (module docstring); a dict of the measures."""
    t0 = time.perf_counter()
    trial = _MonitoredTrial(scene, seed)
    trial.max_steps = int(steps)
    if prepare is not None:
        prepare(trial)
    res = trial.run()
    wall = time.perf_counter() - t0
    m = dict(trial.mon)
    horizon_reached = (res.status == "failed" and res.failure_reason.startswith("step limit")
                       and res.steps == int(steps))
    e_ok = m["fluid_energy_ratio_max"] <= FLUID_ENERGY_GROWTH_MAX
    v_ok = m["particle_speed_max"] <= PARTICLE_SPEED_MAX * trial.v_ref
    ov_ok = max(m["overlap_pair_max_d"], m["overlap_wall_max_d"]) < OVERLAP_MAX_D
    mass_ok = m["mass_drift_max"] <= 1e-6 if scene.precision == "f64" else m["mass_drift_max"] <= 1e-3
    der = scene.derived
    out = {
        "ok": bool(horizon_reached and e_ok and v_ok and ov_ok and mass_ok and m["checks"] > 0),
        "horizon_steps": int(steps), "steps": int(res.steps),
        "horizon_D": float(res.D_end), "t_end_s": float(res.t_end),
        "status": res.status, "end_reason": res.failure_reason,
        "ran_horizon": bool(horizon_reached), "energy_bounded": bool(e_ok and v_ok),
        "overlap_ok": bool(ov_ok), "mass_ok": bool(mass_ok),
        "n_sub": int(res.n_sub), "n_sub_reason": res.n_sub_reason,
        "particle_speed_max_over_v": m["particle_speed_max"] / trial.v_ref,
        "n_injected": int(res.n_injected), "n_exits": int(res.n_exits),
        "injection": res.injection, "wall_s": wall,
        "grid": [int(der["nx"]), int(der["ny"]), int(der["nz"])],
        "mach_lu_mean": float(der["mach_lu"]),
        "scene": {k: v for k, v in scene.as_dict().items()
                  if k in ("phi", "w_d", "St", "G", "Ad_w", "Ad_p", "A132", "resolution", "h_d",
                           "l_d", "tau", "collision", "precision")},
        **{k: v for k, v in m.items()},
    }
    return out


def _trial_record(name, res, extra=None):
    ov = max(res["overlap_pair_max_d"], res["overlap_wall_max_d"])
    return Record(name, ov, 0.0, OVERLAP_MAX_D, "max overlap / d", res["ok"], {**res, **(extra or {})})


def _refusal(name, build, field_expected):
    """Record of a case that must be refused before it starts: ``build()`` must raise
    ParameterError whose field is ``field_expected``; value = 1 if refused so."""
    try:
        build()
    except ParameterError as e:
        one_line = "\n" not in str(e)
        ok = e.field == field_expected and one_line
        return Record(name, 1.0, 1.0, 0.0, "refused (1) / ran (0)", ok,
                      {"refused": True, "field": e.field, "reason": str(e), "one_line": one_line,
                       "field_expected": field_expected, "n_sub": None,
                       "n_sub_reason": "refused before set-up: no step, so no n_sub"})
    return Record(name, 0.0, 1.0, 0.0, "refused (1) / ran (0)", False,
                  {"refused": False, "field_expected": field_expected})
