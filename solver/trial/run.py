"""One clogging trial in the ridged test cell (docs/design.md §3, §5; paper §3.1–3.2): ``run_trial``.

``Scene`` (frozen) holds a grid point (w/d, φ̄, St or G, Ad_w or A132, Ad_p or A131, μ, d), the
scene block of the campaign and the solver options; its derived SI/lattice values
(:func:`solver.trial.derive.derive`) are computed and validated when it is built, so unphysical input
raises :class:`~solver.errors.ParameterError` before any step.

``run_trial(scene, seed, *, progress=None, checkpoint=None, snapshot=None) -> TrialResult``

Set-up: the test cell (:func:`solver.lbm.geometry.test_cell`); the fluid driven by the body force
G ẑ (lattice units), initialised with the planar Poiseuille profile of mean ⟨v⟩ (2.10) between the
recessed planes (``init_flow="poiseuille"``; ``"rest"`` starts at rest) so the trial does not
spend its first w²/ν developing the flow; an empty DEM; the trial's Generator
``numpy.random.default_rng(seed)`` drives the injection and nothing else.

Each loop iteration (one LBM step):

1. injection, every K steps (K = steps for the suspension to move ``inject_every_d`` = 0.05 d at
   ⟨v⟩): random non-overlapping positions in z ∈ [l/10, l/5] topping the region's φ̄ up to the
   target (:func:`solver.trial.injection.inject`, centre count); new particles start at the
   ε-weighted local fluid velocity (``inject_velocity="fluid"``; ``"rest"``: at rest, an ablation). While the region is saturated (random sequential addition
   jammed) K doubles, up to 16×, and returns to its base value at the first unsaturated call;
2. :meth:`CoupledSystem.step`: map → scatter → LBM → gather → n_sub DEM sub-steps → removal at
   the outlet z ≥ l (exit times stamped by the DEM); the particle also gets G V_p ẑ
   (``pressure_force``): the body force stands for a pressure gradient, which acts on the
   particle's volume as well as on the fluid;
3. :class:`~solver.trial.progress.TrialProgress`: exit stamps, D̄ (3.1) from the moving
   particles, clog state (criterion of that module: no exit and no δ advance of the moving front
   over W = ``clog_window_d`` d/⟨v⟩ while the channel is occupied);
4. cheap health checks each step (finite particle state and hydrodynamic force, particle
   lattice Mach ≤ 0.3, no particle upstream of z = −d); full checks every ``health_every``
   steps and at each sample: fluid NaN/Inf, lattice Mach > 0.3, |ρ − 1| > 0.8 at a node no particle covers
   fully and ρ ≤ 0 at one a particle covers (``Fluid.fields``; design §8 item 13), overlap
   > 5 % d (pairs, walls, ridges), fluid mass drift > 1e-6 relative (1e-3 for f32); a failed check ends the
   trial as ``failed`` with the diagnosis (never an outcome);
5. a sample (t, D̄, exits, ⟨v⟩, n) each time D̄ passes the next stop_D/200, or at the latest
   after 1/100 of the nominal step count (so a clogged trial is sampled too); ``progress`` is
   called with it; the series is thinned to ≤ 200 samples at the end;
6. ``snapshot`` every its ``every_steps``; a checkpoint when ``every_seconds`` of wall time have
   passed since the last (or every ``every_steps`` steps when the checkpoint object has that
   attribute: deterministic, for tests); removed particles are dropped from the state every
   256 steps (deterministic, so restarts replay it).

Stop: clogged (early); or D̄ has reached stop_D (at time t_stop) and either the clog state is
"flowing" or the clog window running at t_stop has restarted after it (the suspension made
progress after the stop, so it was not clogged then). A window running at t_stop that completes
without restart is a clog that began before the stop (t_clog ≤ t_stop) and counts; so the wait
past the stop is at most W. A step limit of ``max_steps_factor`` × (nominal steps to stop_D + W
+ one transit of the cell) ends the trial as ``failed`` (it did not reach its D̄: no outcome).

Checkpoints hold the whole state (populations, DEM, progress, the Generator, counters) through
:mod:`solver.trial.checkpoint`; a run resumed from one gives a bit-identical result to one never
interrupted (same machine and thread count). The solver does no file I/O.
"""
from __future__ import annotations

import math
import time

import numpy as np

from solver.trial import checkpoint as _ckpt
from solver.trial import health as _health
from solver.trial.health_series import (HEALTH_COLUMNS, health_series,  # noqa: F401 (re-export)
                                        interior_moving_max, thin_list)
from solver.trial.injection import InjectionRegion, inject, region_solid_fraction
from solver.trial.progress import ClogCriterion, TrialProgress
from solver.trial.arch import arch_census
from solver.trial.arch_track import ARCH_EVERY_D, ArchTimeline, observe_arches
from solver.dem import DEM, DEMParams, Geometry, make_state
from solver.errors import ParameterError
from solver.lbm.fluid import Fluid
from solver import backend as _backend
from solver.coupling.system import CoupledSystem
from solver.trial.scene import Scene, poiseuille_profile  # noqa: F401  (re-exported)
from solver.trial.result import TrialResult  # noqa: F401  (re-exported)

SOLVER_VERSION = "solver.coupled/1"
MAX_SERIES = 200
PARTICLE_MACH_MAX = 0.3
MASS_DRIFT_MAX = {"f64": 1e-6, "f32": 1e-3}   # relative; f32 populations accumulate round-off


# ---------------------------------------------------------------------------------------------
# the trial
# ---------------------------------------------------------------------------------------------
class _Failed(Exception):
    pass


def _backend_classes(backend: str):
    """(fluid class, coupled-system class) of a backend (solver.backend)."""
    if backend == "cuda":
        from solver.coupling.cuda_system import CudaCoupledSystem
        from solver.lbm.cuda_fluid import CudaFluid
        return CudaFluid, CudaCoupledSystem
    return Fluid, CoupledSystem


class Trial:
    """A trial's full state; :func:`run_trial` is ``Trial(scene, seed).run(...)``. Exposed so
    tests and verification can reach into the system (e.g. force a blow-up) before running."""

    def __init__(self, scene: Scene, seed: int):
        if not isinstance(scene, Scene):
            raise ParameterError("scene", f"expected solver.Scene, got {type(scene).__name__}")
        _backend.require(scene.backend)
        self.scene = scene
        self.seed = int(seed)
        der = scene.derived
        self.cell = cell = scene.cell()
        self.units = u = scene.units()
        dx = u.dx_si
        self.R = 0.5 * der["d_si"]
        self.d = der["d_si"]
        mat = scene.material()
        self.law = (mat.y_eff, mat.g_eff, mat.friction)   # Y*, G*, μ for the arch timeline
        self.v_ref = der["v_mean_si"]
        dtype = np.float32 if scene.precision == "f32" else np.float64
        # fluid: body force G ẑ, Poiseuille start between the recessed planes
        u0 = None
        if scene.init_flow == "poiseuille":
            W = cell.upper_plane_x
            xc = np.arange(cell.nx) + 0.5 - cell.origin_x
            prof = poiseuille_profile(xc, W, der["v_mean_lu"])
            u0 = np.zeros((3,) + cell.shape)
            u0[2] = prof[:, None, None]
            u0[:, cell.solid.astype(bool)] = 0.0
        FluidOf, SystemOf = _backend_classes(scene.backend)
        fluid = FluidOf(cell.shape, scene.tau, collision=scene.collision,
                      body_force=(0.0, 0.0, der["G_lu"]), solid=cell.solid, dtype=dtype,
                      psm=True, u_target=1.5 * der["v_mean_lu"], u0=u0,
                      solid_operator=scene.solid_operator, weighting=scene.psm_weighting,
                      wall_fractions=cell.wall_fractions(), wall_scheme=cell.wall_scheme,
                      wall_covered_halfway=True)
        self.mass0 = None
        rb = cell.ridge_boxes
        boxes = np.stack([rb[:, [0, 2, 4]], rb[:, [1, 3, 5]]], axis=1) * dx if len(rb) else np.zeros((0, 2, 3))
        geom = Geometry(cell.upper_plane_x * dx, cell.ny * dx, cell.nz * dx, boxes)
        params = DEMParams(scene.material(), der["A132"], der["A131"], scene.dlvo)
        state = make_state(np.zeros((0, 3)), self.R, scene.material().density)
        dem = DEM(state, params, geom)
        bf = np.array([0.0, 0.0, der["G_si"]]) if scene.pressure_force else None
        self.system = SystemOf(fluid, dem, u, o_x=cell.origin_x, n_sub=der["n_sub"],
                                    method=scene.mapping, apply_torque=scene.apply_torque,
                                    body_force_per_volume_si=bf,
                                    radius_offset_lu=scene.radius_offset_lu)
        self.region = InjectionRegion.channel(cell.w_lu * dx, cell.a_lu * dx, cell.ny * dx,
                                              cell.nz * dx, rb * dx)
        self.obstacles_si = rb * dx
        self.x_hi = cell.upper_plane_x * dx
        self.rng = np.random.default_rng(self.seed)
        self.progress = TrialProgress(self.d, self.v_ref, ClogCriterion(
            window_d=scene.clog_window_d, front_tol_d=scene.clog_front_tol_d,
            v_stop_frac=scene.v_stop_frac))
        steps_per_D = der["steps_per_D"]
        self.nominal_steps = int(math.ceil(der["lbm_steps_estimate"]))
        self.k_base = max(1, int(round(scene.inject_every_d * steps_per_D)))
        # by steps, not by D̄: D̄ stands still while the suspension is arrested
        self.arch_every_steps = max(1, int(round(ARCH_EVERY_D * steps_per_D)))
        self.sample_max_steps = max(1, self.nominal_steps // 100)
        # nominal steps + a clog window + one transit of the cell, times the factor
        self.max_steps = int(math.ceil(scene.max_steps_factor * (
            self.nominal_steps + (scene.clog_window_d + scene.l_d) * steps_per_D)))
        # loop counters (checkpointed)
        self.step_no = 0
        self.next_inject = 0
        self.k_inject = self.k_base
        self.next_D = 0.0
        self.last_sample_step = -1
        self.n_injected = 0
        self.n_saturated = 0
        self.n_inject_calls = 0
        self.phi_after_sum = 0.0
        self.phi_samples = []
        self.health: list[tuple] = []         # HEALTH_COLUMNS rows (checkpointed)
        self.v_max_since = 0.0                # largest particle speed since the last health row
        self.last_check: tuple | None = None  # the latest full check's (t, ρ dev, Ma, overlap,
        #                                       drift, ρ dev at B < 1)
        self.arches = ArchTimeline(self.d, self.region.h)
        self.stop_reason = ""
        self.t_stop = math.nan                # time D̄ first reached stop_D
        self.wall_before = 0.0

    # -- pieces ---------------------------------------------------------------------------------
    def _live(self):
        s = self.system.state
        live = np.flatnonzero(s.alive)
        return s, live

    def _inject(self):
        s, live = self._live()
        res = inject(s.position[live], self.R, self.region, self.scene.phi, self.rng)
        self.n_inject_calls += 1
        self.phi_after_sum += res.phi_achieved
        if res.saturated:
            self.n_saturated += 1
            self.k_inject = min(16 * self.k_base, 2 * self.k_inject)
        else:
            self.k_inject = self.k_base
        if res.n_inserted:
            v = (self.system.local_fluid_velocity_si(res.positions, self.R)
                 if self.scene.inject_velocity == "fluid" else np.zeros((res.n_inserted, 3)))
            new = make_state(res.positions, self.R, self.scene.material().density, velocity=v)
            self.system.add_particles(new)
            self.n_injected += res.n_inserted
        self.next_inject = self.step_no + self.k_inject

    def _cheap_check(self, live):
        s = self.system.state
        bad = _health.check_finite(position=s.position[live], velocity=s.velocity[live],
                                   hydrodynamic_force=self.system.hydro_force_si[live])
        if bad:
            raise _Failed(bad)
        if len(live):
            vmax = float(np.sqrt((s.velocity[live] ** 2).sum(1)).max())
            if not vmax <= self.v_max_since:
                self.v_max_since = vmax
            ma = vmax * (self.units.dt_si / self.units.dx_si) * math.sqrt(3.0)
            if not ma <= PARTICLE_MACH_MAX:
                raise _Failed(f"particle lattice Mach number {ma:.3g} exceeds {PARTICLE_MACH_MAX:g} "
                              "(a particle moves too far per LBM step for the coupling)")
            zmin = float(s.position[live, 2].min())
            if zmin < -self.d:
                raise _Failed(f"a particle left the domain upstream (z = {zmin / self.d:.2f} d)")

    def _full_check(self):
        """The full health checks; their measured values go to ``last_check`` first (read-only:
        nothing here changes the state), so a failing check leaves its numbers in the record."""
        fl = self.system.fluid
        rho_lu, u_lu = fl.fields()
        m = fl.total_mass()
        if self.mass0 is None:
            self.mass0 = m
        drift = abs(m / self.mass0 - 1.0)
        s, live = self._live()
        overlaps = _health.max_overlaps(s.position[live], self.R, self.region.h, 0.0, self.x_hi,
                                        self.obstacles_si)
        B = self.system.psm_weight()
        interior = B >= 1.0 - 1e-12
        self.last_check = (self.system.t_si, _health.density_deviation_max(rho_lu, fl.solid),
                           _health.lattice_mach(u_lu), max(overlaps[0], overlaps[2]) / self.d,
                           drift, _health.density_deviation_max(rho_lu, fl.solid | interior),
                           interior_moving_max(*self.system.interior_density(rho_lu), s,
                                               self.scene.v_stop_frac * self.v_ref))
        bad = _health.check_finite(fluid_velocity=u_lu)
        if bad:
            raise _Failed(bad)
        bad = _health.mach_problem(u_lu)
        if bad:
            raise _Failed("fluid " + bad)
        bad = _health.density_failure(rho_lu, fl.solid, interior=interior)
        if bad:                                    # say where the node is against the particles
            raise _Failed(f"fluid {bad[0]}; {_health.psm_node_context(float(B[bad[1]]))}")
        lim = MASS_DRIFT_MAX[self.scene.precision]
        if not drift <= lim:
            raise _Failed(f"fluid mass drift {drift:.3g} exceeds {lim:g} (mass is conserved by "
                          "the LBM and the PSM operator)")
        bad = _health.overlap_problem(overlaps, self.R)
        if bad:
            raise _Failed(bad)

    def _health_row(self, t: float) -> None:
        """Append a HEALTH_COLUMNS row at time ``t``: the latest full check's values when it was
        taken at ``t``, NaN otherwise (a failure the per-step checks caught), and the largest
        particle speed since the previous row."""
        if self.health and self.health[-1][0] == t:
            return                                  # already recorded
        c = self.last_check
        fluid = c[1:] if c is not None and c[0] == t else (math.nan,) * 6
        self.health.append((float(t),) + tuple(float(x) for x in fluid[:4]) + (self.v_max_since,)
                           + tuple(float(x) for x in fluid[4:6]))
        self.v_max_since = 0.0

    def _sample(self, callback):
        p = self.progress
        p.sample()
        if self.last_check is not None:
            self._health_row(self.last_check[0])
        s, live = self._live()
        self.phi_samples.append(region_solid_fraction(s.position[live], self.R, self.region))
        self.last_sample_step = self.step_no
        if callback is not None:
            callback({"step": self.step_no, "t": p.t, "D": p.D, "exits": p.n_exits,
                      "n_particles": int(len(live)), "n_moving": p.n_moving, "v": p.v_mean,
                      "state": p.state, "phi_region": self.phi_samples[-1]})

    def _observe_arches(self, s, live):
        """The arch timeline's observation (solver.trial.arch_track), every ``arch_every_steps``
        (ARCH_EVERY_D at the scene's ⟨v⟩) and at the end; it reads the state and changes nothing."""
        observe_arches(self.arches, self.progress.D, s, live, self.R, v_ref=self.v_ref,
                       v_frac=self.scene.v_stop_frac, x_lo=0.0, x_hi=self.x_hi, h=self.region.h,
                       boxes=self.obstacles_si, y_eff=self.law[0], g_eff=self.law[1], mu=self.law[2])

    def _snapshot(self, fn):
        s, live = self._live()
        sysm = self.system
        dx = self.units.dx_si
        fn({
            "particles": {"position": s.position[live].copy(), "radius": s.radius[live].copy(),
                          "velocity": s.velocity[live].copy()},
            "fluid": {"u": sysm.fluid_velocity_si(), "solid_fraction": sysm.solid_fraction(),
                      "solid": sysm.fluid.solid.copy()},
            "dx_si": dx, "origin_si": np.array([(0.5 - self.cell.origin_x) * dx, 0.5 * dx, 0.5 * dx]),
            "step": self.step_no, "t": sysm.t_si, "D": self.progress.D, "exits": self.progress.n_exits,
            # what a figure of the deposit needs: the cell (x from the lower recessed plane to
            # x_hi, y and z periodic), the ridges' boxes and the clog criterion's stationary speed
            "cell_si": {"d": self.d, "x_hi": self.x_hi, "h": self.cell.ny * dx, "l": self.cell.nz * dx,
                        "ridge_boxes": self.obstacles_si.copy(),
                        "v_stationary": self.scene.v_stop_frac * self.v_ref},
        })

    # -- checkpoint -----------------------------------------------------------------------------
    def state_dict(self) -> dict:
        return {
            "format": SOLVER_VERSION, "seed": self.seed, "scene": self.scene.identity(),
            "system": self.system.state_dict(), "rng": self.rng,
            "progress": self.progress.state_dict(), "mass0": self.mass0,
            "counters": {k: getattr(self, k) for k in (
                "step_no", "next_inject", "k_inject", "next_D", "last_sample_step", "n_injected",
                "n_saturated", "n_inject_calls", "phi_after_sum", "t_stop")},
            "phi_samples": np.array(self.phi_samples, dtype=np.float64),
            "health": np.array(self.health, dtype=np.float64).reshape(-1, len(HEALTH_COLUMNS)),
            "v_max_since": self.v_max_since,
            "arches": self.arches.state_dict(),
            "wall_before": self.wall_before,
        }

    def load_state_dict(self, d: dict) -> None:
        if d.get("format") != SOLVER_VERSION or d.get("seed") != self.seed or d.get("scene") != self.scene.identity():
            raise ParameterError("checkpoint", "checkpoint belongs to another scene, seed or solver version")
        self.system.load_state_dict(d["system"])
        self.rng = d["rng"]
        self.progress = TrialProgress.from_state_dict(d["progress"])
        self.mass0 = d["mass0"]
        for k, v in d["counters"].items():
            setattr(self, k, v)
        self.phi_samples = [float(x) for x in d["phi_samples"]]
        if "health" in d:           # a checkpoint from before the health series starts it empty
            pad = (math.nan,) * len(HEALTH_COLUMNS)        # rows from before a column: NaN there
            self.health = [(tuple(float(x) for x in r) + pad)[:len(HEALTH_COLUMNS)]
                           for r in d["health"]]
            self.v_max_since = float(d["v_max_since"])
        if "arches" in d:           # a checkpoint from before the arch timeline starts it empty
            self.arches.load_state_dict(d["arches"])
        self.wall_before = float(d["wall_before"])

    # -- the loop -------------------------------------------------------------------------------
    def run(self, *, progress=None, checkpoint=None, snapshot=None) -> TrialResult:
        t_start = time.perf_counter()
        if checkpoint is not None:
            blob = checkpoint.load()
            if blob:
                self.load_state_dict(_ckpt.loads(blob))
        ck_seconds = getattr(checkpoint, "every_seconds", None) if checkpoint is not None else None
        ck_steps = getattr(checkpoint, "every_steps", None) if checkpoint is not None else None
        last_ck = time.perf_counter()
        snap_every, snap_fn = (snapshot if snapshot is not None else (0, None))
        p = self.progress
        sysm = self.system
        dt = self.units.dt_si
        dD = self.scene.stop_D / MAX_SERIES
        status, reason = "done", ""
        try:
            if self.step_no == 0 and self.mass0 is None:
                self._full_check()
            while True:
                if self.step_no >= self.next_inject:
                    self._inject()
                removed = sysm.step(1)
                self.step_no += 1
                s = sysm.state
                if len(removed):
                    p.record_exits(s.exit_time[removed])
                live = np.flatnonzero(s.alive)
                self._cheap_check(live)
                p.step(sysm.t_si, dt, s.position[live, 2], s.velocity[live])
                if self.step_no % self.arch_every_steps == 0:
                    self._observe_arches(s, live)
                if self.step_no % 256 == 0:
                    sysm.compact()
                sample = p.D >= self.next_D or self.step_no - self.last_sample_step >= self.sample_max_steps
                if self.step_no % int(self.scene.health_every) == 0 or sample:
                    self._full_check()
                if p.D >= self.scene.stop_D and math.isnan(self.t_stop):
                    self.t_stop = p.t
                done = p.clogged or (not math.isnan(self.t_stop) and (
                    p.state != "stalled" or p.window_start > self.t_stop))
                if sample or done:
                    while self.next_D <= p.D:
                        self.next_D += dD
                    self._sample(progress)
                if snap_fn is not None and snap_every and self.step_no % int(snap_every) == 0:
                    self._snapshot(snap_fn)
                if done:
                    self.stop_reason = "clogged" if p.clogged else "stop_D"
                    break
                if self.step_no >= self.max_steps:
                    raise _Failed(f"step limit {self.max_steps} reached at D̄ = {p.D:.3g} of "
                                  f"{self.scene.stop_D:g} (suspension too slow to finish)")
                if checkpoint is not None:
                    now = time.perf_counter()
                    due = (ck_steps and self.step_no % int(ck_steps) == 0) or (
                        not ck_steps and ck_seconds is not None and now - last_ck >= ck_seconds)
                    if due:
                        self.wall_before += now - t_start
                        t_start = now
                        checkpoint.save(_ckpt.dumps(self.state_dict()))
                        last_ck = time.perf_counter()
        except _Failed as e:
            status, reason = "failed", str(e)
            self._health_row(self.system.t_si)      # the failing step's numbers
        except (ParameterError, FloatingPointError, ZeroDivisionError, ValueError) as e:
            # raised inside the numerics after the set-up was validated: the numbers broke
            status, reason = "failed", f"{type(e).__name__} during step {self.step_no}: {e}"
            self._health_row(self.system.t_si)
        wall = self.wall_before + (time.perf_counter() - t_start)
        return self._result(status, reason, wall)

    def _result(self, status, reason, wall) -> TrialResult:
        p = self.progress
        if status == "done" and (not p._series or p._series[-1][0] != p.t):
            p.sample()
        rec = p.record_fields()
        ser = _thin(rec["series"], MAX_SERIES)
        ser["n_present"] = thin_list(p.series()["n_present"].astype(float).tolist(), MAX_SERIES)
        s, live = self._live()
        der = self.scene.derived
        clogged = bool(rec["clogged"]) and status == "done"
        phi_mean = float(np.mean(self.phi_samples)) if self.phi_samples else math.nan
        if status == "done" and self.step_no % self.arch_every_steps:
            self._observe_arches(s, live)          # the state the trial ends in
        arch = {}
        if clogged:
            arch = arch_census(s.position[live], s.velocity[live], self.R, x_lo=0.0,
                               x_hi=self.x_hi, h=self.region.h, boxes=self.obstacles_si,
                               v_ref=self.v_ref, v_frac=self.scene.v_stop_frac)
        return TrialResult(
            status=status, clogged=clogged, failure_reason=reason,
            t_clog=rec["t_clog"] if clogged else math.nan,
            D_clog=rec["D_clog"] if clogged else math.nan,
            t_end=p.t, D_end=p.D, phi_achieved=phi_mean, phi_target=self.scene.phi,
            n_sub=int(der["n_sub"]), n_sub_reason=str(der["n_sub_reason"]), steps=self.step_no,
            n_injected=self.n_injected, n_exits=p.n_exits, n_present_end=int(len(live)),
            series=ser, exit_times=p.exit_times.tolist(), wall_time=wall,
            derived=dict(der),
            injection={"every_steps": self.k_base, "calls": self.n_inject_calls,
                       "saturated_calls": self.n_saturated,
                       "phi_after_injection_mean": float(self.phi_after_sum / self.n_inject_calls
                                                    if self.n_inject_calls else math.nan),
                       "phi_region_mean": phi_mean, "count": "centre"},
            scene=self.scene.as_dict(), seed=self.seed,
            provenance={"solver": SOLVER_VERSION, "stop_reason": self.stop_reason,
                        "clog_criterion": {"window_d": self.scene.clog_window_d,
                                           "front_tol_d": self.scene.clog_front_tol_d,
                                           "v_stop_frac": self.scene.v_stop_frac},
                        "pressure_force": self.scene.pressure_force,
                        "apply_torque": self.scene.apply_torque, "mapping": self.scene.mapping,
                        "hydrodynamic_radius": self.scene.hydrodynamic_radius,
                        "radius_offset_lu": float(self.scene.radius_offset_lu),
                        "walls": self.scene.walls,
                        "psm_weighting": self.scene.psm_weighting,
                        "solid_operator": self.scene.solid_operator},
            arch=arch, arches=self.arches.summary(),
            health=health_series(self.health, MAX_SERIES),
        )


def _thin(series: dict, n: int) -> dict:
    return {k: thin_list(v, n) for k, v in series.items()}


def checkpoint_progress(blob: bytes) -> dict:
    """Where the trial a checkpoint holds had got to (no I/O: the caller reads the bytes).

    Keys: ``step`` (LBM steps done), ``t`` (s, simulated), ``D`` (D̄, (3.1)), ``exits``, ``injected``, ``present`` and ``moving`` (particles at the last sample), ``state``
    (the clog criterion's: flowing, stalled, i.e. in its clog window, or clogged), ``wall_s`` (wall seconds the trial
    has run, all its legs) and ``seed``. Raises :class:`solver.trial.checkpoint.CheckpointError`
    for bytes that are not a checkpoint, and ParameterError for one of another solver version.
    """
    d = _ckpt.loads(blob)
    if d.get("format") != SOLVER_VERSION:
        raise ParameterError("checkpoint", f"written by solver {d.get('format')!r}, this is {SOLVER_VERSION!r}")
    p, c = d["progress"], d["counters"]
    return {"step": int(c["step_no"]), "t": float(p["t"]), "D": float(p["D"]),
            "exits": int(len(p["exit_times"])),
            "injected": int(c["n_injected"]), "present": int(p["n_present"]),
            "moving": int(p["n_moving"]), "state": str(p["state"]),
            "wall_s": float(d["wall_before"]), "seed": int(d["seed"])}


def run_trial(scene: Scene, seed: int, *, progress=None, checkpoint=None, snapshot=None) -> TrialResult:
    """Run one trial of ``scene`` with the injection seeded by ``seed`` (module docstring).

    ``progress``: callable(dict) at each sample; ``checkpoint``: object with ``load() -> bytes |
    None``, ``save(bytes)`` and ``every_seconds`` (optional ``every_steps``); ``snapshot``:
    ``(every_steps, callable(dict))``. Raises ParameterError for unphysical input before any step;
    numerical failures come back as ``status="failed"`` with the diagnosis.
    """
    return Trial(scene, seed).run(progress=progress, checkpoint=checkpoint, snapshot=snapshot)
