"""Trial progress: the dimensionless distance D̄ (3.1), exit time stamps, ⟨v⟩ series, and clog
detection (docs/design.md §5, paper §3.2).

Units: any consistent set (the trial uses SI: m, s, m s⁻¹). ``d`` is the particle diameter,
``v_ref`` the scene's nominal mean velocity ⟨v⟩ (from St, (2.10)), z the streamwise coordinate.

D̄ (3.1)
-------
``D̄ = Σ_i ⟨v⟩_i δt / d`` where ⟨v⟩_i is the mean streamwise velocity v_z of the *moving*
particles at step i. "Moving" (the paper: "non-zero velocity") is ``|v| > v_stop``,
``v_stop = v_stop_frac · v_ref`` (default 1 %): arched and wall-attached particles only jitter at
contact scales, far below that, and are left out. No moving particle → ⟨v⟩_i = 0, D̄ does not
advance (which is why a clogged trial needs the detector to stop).

Clog criterion (decided here; see :class:`ClogCriterion`)
----------------------------------------------------------
The trial is *clogged* when, over a continuous window of length ``W = window_d · d / v_ref``
(default 20 d/⟨v⟩):

1. no particle exits;
2. the channel is occupied (≥ ``min_present`` particles);
3. the moving-particle front has stopped advancing: the front is the largest z among the moving
   particles; it is compared with a reference position that is set when the window (re)starts and
   only ever moves downstream: whenever the front gets more than ``δ = front_tol_d · d``
   (default 1 d) past the reference, the window restarts with the reference at the current front.

Any exit, or an empty channel, resets the state to flowing. ``t_clog`` is the start of the
window that completed (the last time the suspension made progress: the last exit or the last δ
advance of the front), ``D_clog`` = D̄ then; ``t_detected`` = t_clog + W (or later).

Why: the paper classifies by the exit count becoming constant (figure 9) at complete channel
clogging. "No exit for a window" alone misfires (i) during the filling transient, when no particle
has reached the outlet yet (≈ 17 d/⟨v⟩ at full speed, longer in slow dense flow), and (ii) in
sparse suspensions with long gaps between exits; in both the front of moving particles advances,
so condition 3 rejects them. After a real clog, particles downstream of the arch flush out (the
last exits), those upstream stop, and newly injected ones travel only up to the bed's face, so the
front never again gets past its reference by δ. Wall-attached (stationary) particles are not
moving and do not hold the front. Limits (by construction, documented): a flow whose front
advances slower than δ/W = 0.05 ⟨v⟩ (defaults) with no exit for W is classed as stalled; a
channel holding only stationary particles with no exit for W is clogged. When the trial reaches
its D̄ stop while a window is running but not complete, :meth:`TrialProgress.outcome_at_stop`
says ``"pending"``: the recommended policy is to keep stepping until it resolves (at most W more).
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..errors import ParameterError

FLOWING, STALLED, CLOGGED = "flowing", "stalled", "clogged"


@dataclass(frozen=True)
class ClogCriterion:
    """Parameters of the clog criterion (module docstring). Dimensionless multiples of d, ⟨v⟩."""

    window_d: float = 20.0      # W = window_d · d / v_ref
    front_tol_d: float = 1.0    # δ = front_tol_d · d
    v_stop_frac: float = 0.01   # moving ⇔ |v| > v_stop_frac · v_ref
    min_present: int = 1        # "occupied" ⇔ at least this many particles in the channel

    def __post_init__(self):
        if not (self.window_d > 0 and self.front_tol_d > 0 and self.v_stop_frac > 0
                and self.min_present >= 1):
            raise ParameterError("clog_criterion", f"all parameters must be positive: {self}")


def moving_mean_velocity(vel, v_stop: float) -> tuple[float, int]:
    """(mean v_z of particles with |v| > v_stop, their number); (0.0, 0) when none move."""
    vel = np.asarray(vel, dtype=np.float64).reshape(-1, 3)
    moving = np.einsum("ij,ij->i", vel, vel) > v_stop * v_stop
    n = int(moving.sum())
    return (float(vel[moving, 2].mean()) if n else 0.0), n


class TrialProgress:
    """D̄, exits, series and the clog state machine of one trial.

    Per LBM step, after the DEM sub-steps and the outlet removal:
    ``record_exits(times)`` (the exit time stamps of that step, may be empty), then
    ``step(t, dt, z, vel)`` with the time at the end of the step, the step length and the present
    particles' z (n,) and velocities (n, 3). ``sample(t)`` appends one row to the series (call it
    every K steps). ``state_dict()`` / ``from_state_dict()`` round-trip it through
    :mod:`solver.trial.checkpoint` bit-exactly.
    """

    def __init__(self, d: float, v_ref: float, criterion: ClogCriterion = ClogCriterion()):
        if not (d > 0 and v_ref > 0 and math.isfinite(d) and math.isfinite(v_ref)):
            raise ParameterError("progress", f"d and v_ref must be positive (got {d}, {v_ref})")
        self.d = float(d)
        self.v_ref = float(v_ref)
        self.criterion = criterion
        self.window = criterion.window_d * d / v_ref
        self.front_tol = criterion.front_tol_d * d
        self.v_stop = criterion.v_stop_frac * v_ref
        self.D = 0.0
        self.t = 0.0
        self.n_steps = 0
        self.v_mean = 0.0
        self.n_moving = 0
        self.n_present = 0
        self.state = FLOWING
        self.window_start = 0.0      # t at which the running window began
        self.D_window_start = 0.0
        self.front_ref = -math.inf
        self.t_clog = math.nan
        self.D_clog = math.nan
        self.t_detected = math.nan
        self._exit_times: list[float] = []
        self._new_exits = 0
        self._series: list[tuple] = []

    # -- inputs --------------------------------------------------------------------------------
    def record_exits(self, times) -> None:
        """Time-stamp particles that left through the outlet (z ≥ l) during the current step."""
        t = np.atleast_1d(np.asarray(times, dtype=np.float64))
        self._exit_times.extend(float(x) for x in np.sort(t))
        self._new_exits += len(t)

    def step(self, t: float, dt: float, z, vel) -> str:
        """Advance D̄ by ⟨v⟩ dt / d and update the clog state at time ``t``. Returns the state."""
        vel = np.asarray(vel, dtype=np.float64).reshape(-1, 3)
        z = np.asarray(z, dtype=np.float64).reshape(-1)
        if len(z) != len(vel):
            raise ParameterError("progress", "z and vel must describe the same particles")
        self.v_mean, self.n_moving = moving_mean_velocity(vel, self.v_stop)
        self.D += self.v_mean * dt / self.d
        self.t = float(t)
        self.n_steps += 1
        self.n_present = len(z)
        if self.state != CLOGGED:
            moving = np.einsum("ij,ij->i", vel, vel) > self.v_stop * self.v_stop
            front = float(z[moving].max()) if moving.any() else -math.inf
            self._update_state(front)
        self._new_exits = 0
        return self.state

    def _restart(self, front: float) -> None:
        self.window_start = self.t
        self.D_window_start = self.D
        self.front_ref = front

    def _update_state(self, front: float) -> None:
        if self._new_exits > 0 or self.n_present < self.criterion.min_present:
            self.state = FLOWING
            return
        if self.state == FLOWING:
            self.state = STALLED
            self._restart(front)
            return
        if front > self.front_ref + self.front_tol:        # the front got δ further: progress
            self._restart(front)
        elif self.t - self.window_start >= self.window:
            self.state = CLOGGED
            self.t_clog = self.window_start
            self.D_clog = self.D_window_start
            self.t_detected = self.t

    def sample(self, t: float | None = None) -> None:
        """Append (t, D̄, ⟨v⟩, n_moving, n_present, n_exits) to the series."""
        self._series.append((self.t if t is None else float(t), self.D, self.v_mean,
                             self.n_moving, self.n_present, len(self._exit_times)))

    # -- outputs -------------------------------------------------------------------------------
    @property
    def clogged(self) -> bool:
        return self.state == CLOGGED

    @property
    def exit_times(self) -> np.ndarray:
        """Exit time stamps, ascending within each step (one per particle that left)."""
        return np.array(self._exit_times, dtype=np.float64)

    @property
    def n_exits(self) -> int:
        return len(self._exit_times)

    def exit_count_at(self, t) -> np.ndarray:
        """Cumulative exit count at time(s) t (exits at exactly t included)."""
        return np.searchsorted(np.sort(self.exit_times), np.asarray(t, dtype=np.float64), side="right")

    def series(self) -> dict[str, np.ndarray]:
        """The sampled series as arrays: t, D, v_mean, n_moving, n_present, n_exits."""
        a = np.array(self._series, dtype=np.float64).reshape(-1, 6)
        return {"t": a[:, 0], "D": a[:, 1], "v_mean": a[:, 2],
                "n_moving": a[:, 3].astype(np.int64), "n_present": a[:, 4].astype(np.int64),
                "n_exits": a[:, 5].astype(np.int64)}

    def outcome_at_stop(self) -> str:
        """"clogged", "not_clogged" or "pending" (a window is running, not yet W long)."""
        if self.state == CLOGGED:
            return "clogged"
        return "pending" if self.state == STALLED else "not_clogged"

    def record_fields(self) -> dict:
        """The progress part of a trial record in the framework's format
        (``clogcampaign.collect``): clogged, t_clog, D_clog, t_end, D_end and
        series {t, D, exits, v} (lists; v = ⟨v⟩ of the moving particles). Units are the caller's
        (SI in a trial: s, m s⁻¹). Call after :meth:`sample` at the last step."""
        s = self.series()
        return {
            "clogged": self.clogged,
            "t_clog": self.t_clog if self.clogged else math.nan,
            "D_clog": self.D_clog if self.clogged else math.nan,
            "t_end": self.t, "D_end": self.D,
            "series": {"t": s["t"].tolist(), "D": s["D"].tolist(),
                       "exits": s["n_exits"].astype(float).tolist(), "v": s["v_mean"].tolist()},
        }

    # -- checkpoint ------------------------------------------------------------------------------
    def state_dict(self) -> dict:
        """Plain dict of floats, ints, strings and arrays (for :mod:`.checkpoint`)."""
        return {
            "d": self.d, "v_ref": self.v_ref, "criterion": asdict(self.criterion),
            "D": self.D, "t": self.t, "n_steps": self.n_steps, "v_mean": self.v_mean,
            "n_moving": self.n_moving, "n_present": self.n_present, "state": self.state,
            "window_start": self.window_start, "D_window_start": self.D_window_start,
            "front_ref": self.front_ref, "t_clog": self.t_clog, "D_clog": self.D_clog,
            "t_detected": self.t_detected, "new_exits": self._new_exits,
            "exit_times": self.exit_times,
            "series": np.array(self._series, dtype=np.float64).reshape(-1, 6),
        }

    @classmethod
    def from_state_dict(cls, s: dict) -> "TrialProgress":
        p = cls(s["d"], s["v_ref"], ClogCriterion(**s["criterion"]))
        for k in ("D", "t", "v_mean", "window_start", "D_window_start", "front_ref", "t_clog",
                  "D_clog", "t_detected"):
            setattr(p, k, float(s[k]))
        p.n_steps, p.n_moving, p.n_present = int(s["n_steps"]), int(s["n_moving"]), int(s["n_present"])
        p.state = str(s["state"])
        p._new_exits = int(s["new_exits"])
        p._exit_times = [float(x) for x in np.asarray(s["exit_times"])]
        p._series = [(float(r[0]), float(r[1]), float(r[2]), int(r[3]), int(r[4]), int(r[5]))
                     for r in np.asarray(s["series"]).reshape(-1, 6)]
        return p
