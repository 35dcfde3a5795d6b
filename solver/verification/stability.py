"""Hard-case stability suite (docs/design.md §4–§5).

Each case is a public function with its parameters (defaults: the reduced scene stated in its
docstring) returning :class:`Record` (s) of group ``stability``. A case either

* runs its horizon with bounded energy, no NaN, overlap < 5 % of d and fluid mass conserved, or
* is refused before any step with a one-line :class:`~solver.errors.ParameterError` whose
  ``field`` names the offending parameter.

Every record's ``details`` carries ``n_sub`` and ``n_sub_reason`` (the bound that chose it, from
:func:`solver.dem.substep.choose_n_sub` via the scene), the largest overlaps / d, the fluid mass
drift, the energy measures and the wall time.

Coupled trial cases (:func:`_run_monitored`): a :class:`solver.trial.run.Trial` of a reduced
scene whose full health check runs every ``health_every`` = 20 steps and is wrapped to record, at
each check, the relative fluid-mass drift, the largest particle–particle and particle–wall
overlap (``solver.trial.health.max_overlaps``), the fluid kinetic energy ½Σρ|u|² (lattice
units) and the largest particle speed. The horizon is a step count: the case sets the trial's
step limit (``Trial.max_steps``) to it and a stop D̄ far beyond, so a trial that survives its
horizon ends with the trial's own "step limit … reached" diagnosis — here the *expected* end; any
other failure (NaN, Mach, overlap, mass drift, particle leaving upstream) is a real one. The
trial's own checks fail it at overlap > 5 % d and relative mass drift > 1e-6 (f64), so "ran its
horizon" already implies those; the monitored values are reported besides.

Energy bound (coupled cases): the fluid kinetic energy never exceeds 1.5 × its initial value (the
flow starts as the planar Poiseuille profile that the body force sustains; particles and ridges
can only take energy out of it), and no particle moves faster than 2 × the Poiseuille peak
1.5⟨v⟩ (a particle is dragged by the fluid; an integrator instability throws it far faster).
"""
from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from solver import dlvo as _dlvo
from solver.coupling.system import CoupledSystem
from solver.trial.run import Scene, Trial
from solver.trial import health as _health
from solver.trial.injection import inject, region_solid_fraction, PHI_CAP
from solver.coupling.units import LatticeUnits
from solver.dem import DEMParams, Material, make_state
from solver.dem.substep import choose_n_sub
from solver.dem.sphere import sphere_mass, sphere_volume
from solver.trial.derive import lattice_time_step
from solver.errors import ParameterError
from .registry import Record as _Record, register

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


# ---------------------------------------------------------------------------------------------
# 1. Ad_w = 70: stiff DLVO, particles in the primary minimum
# ---------------------------------------------------------------------------------------------
def _place_in_primary_minimum(trial: Trial, n_per_wall: int):
    """Put ``n_per_wall`` particles on each recessed plane at the DLVO force minimum ζ_min
    (inside the primary well), at rest, between the ridges and downstream of the injection."""
    sc = trial.scene
    A = trial.scene.derived["A132"]
    d, R = trial.d, trial.R
    zmin = _dlvo.zeta_of_max_adhesion("wall", A, d, **_dlvo_kw(sc.dlvo))
    boxes = trial.obstacles_si
    h, l = trial.region.h, trial.cell.nz * trial.units.dx_si
    pos = []
    for wall, x in enumerate((R + zmin, trial.x_hi - R - zmin)):
        # 1.2 d apart along z, the upper wall's row offset by 0.6 d (no pair overlap across w)
        cand = np.arange(0.3 * l + 0.6 * d * wall, 0.9 * l, 1.2 * d)
        k = 0
        for z in cand:
            if k == n_per_wall:
                break
            p = np.array([[x, 0.5 * h, z]])
            gap_box = _health.max_overlaps(p, R + 2 * _dlvo.CUTOFF, h, -1.0, 1.0, boxes)[2]
            if gap_box > 0:
                continue
            pos.append(p[0])
            k += 1
    pos = np.array(pos)
    trial.system.add_particles(make_state(pos, R, sc.material().density))
    trial.watch = len(pos)
    return zmin


def _dlvo_kw(c):
    return {"kappa": c.kappa, "permittivity": c.permittivity, "psi": c.psi, "sigma": c.sigma,
            "cutoff": c.cutoff, "inner_ramp": c.inner_ramp}


@register(GROUP, quick=False)
def adhesion_70(ad_w=70.0, St=0.025, phi=0.1, steps=6000, n_per_wall=3, seed=1,
                below_steps=600, reduced=None) -> list[_Record]:
    """Ad_w = 70 (stiff DLVO wall, A132 = 18.4e-21 J at St = 0.025, d = 5 µm: table 1's largest
    Hamaker constant), ``n_per_wall`` particles started at rest in the primary minimum of each
    recessed plane plus injection at φ̄ = 0.1.

    Reduced: d/δx = 5, h/d = 4, l/d = 10, ``steps`` = 6000 LBM steps (≈ 2.6 D̄); full case: the
    paper cell (d/δx = 10, h/d = 15, l/d = 20) to D̄ = 200. Pass: the trial runs its horizon
    (bounded energy, no NaN, overlap < 5 % d, mass drift ≤ 1e-6) and the wall particles stay in
    the well (largest wall gap < 2.4σ, the edge of the primary well used by the DEM hard cases;
    a negative gap is Hertz contact with the wall, allowed: the ramped DLVO force stays
    attractive down to ζ = 0, so a particle in the minimum rests on the wall, its overlap
    covered by the 5 % bound). The same trial with the
    system's n_sub forced to 1 (the paper's rule at Ad_w ≥ 70; ω δt ≫ 2 at this coarse δt) is run
    ``below_steps`` steps as the below-the-bound comparison, and with 4 × the chosen n_sub as the
    converged reference. The wall particles start at the force minimum and land on the wall
    (Hertz contact) within those steps; the deepest penetration must agree with the reference
    to 10 % at the chosen n_sub, and n_sub = 1 must fail: leave the well, fail a check, or miss
    the reference penetration by > 50 % (the record requires that failure: otherwise the bound
    would not be shown to matter here). The trial's own health checks do not see this error
    (the penetrations are ≪ 5 % d): it shows only in the wall gap (sampled at the health
    checks, every 20 steps, the same instants in all three runs).

    The single-sphere comparison below/at the bound is :func:`adhesion_70_substep`.
    """
    red = dict(REDUCED, **(reduced or {}))
    sc = Scene(Ad_w=ad_w, St=St, phi=phi, stop_D=1e6, **red)
    zmin_box = {}

    def prep(trial):
        zmin_box["z"] = _place_in_primary_minimum(trial, n_per_wall)

    res = _run_monitored(sc, seed, steps, prep)
    in_well = res["watch_gap_sigma_max"] < WELL_EDGE_SIGMA
    res["zeta_start_sigma"] = zmin_box["z"] / sc.dlvo.sigma

    def prep_below(trial):
        prep(trial)
        trial.system.n_sub = 1

    bel = _run_monitored(sc, seed, below_steps, prep_below)

    def prep_ref(trial):
        prep(trial)
        trial.system.n_sub = 4 * int(sc.derived["n_sub"])

    ref = _run_monitored(sc, seed, below_steps, prep_ref)
    pen = {k: -min(r["watch_gap_sigma_min"], 0.0) for k, r in (("ref", ref), ("below", bel), ("chosen", res))}
    # the first landing on the wall is in the first `below_steps`: the deepest Hertz penetration
    # of the chosen n_sub must agree with 4× n_sub (converged), n_sub = 1 must not
    chosen_converged = abs(pen["chosen"] - pen["ref"]) <= 0.1 * max(pen["ref"], 1e-3)
    below_wrong = abs(pen["below"] - pen["ref"]) > 0.5 * max(pen["ref"], 1e-3)
    below_failed = (not bel["ok"] or not bel["watch_gap_sigma_max"] < WELL_EDGE_SIGMA or below_wrong)
    below = {k: bel[k] for k in ("status", "end_reason", "steps", "ran_horizon", "energy_bounded",
                                 "particle_speed_max_over_v", "overlap_pair_max_d",
                                 "overlap_wall_max_d", "watch_gap_sigma_min", "watch_gap_sigma_max",
                                 "wall_s")}
    below["n_sub"] = 1
    reference = {k: ref[k] for k in ("status", "end_reason", "watch_gap_sigma_min",
                                     "watch_gap_sigma_max", "wall_s")}
    reference["n_sub"] = 4 * int(sc.derived["n_sub"])
    res["ok"] = bool(res["ok"] and in_well and chosen_converged and below_failed)
    out = [_trial_record("adhesion70_trial", res, {"in_well": bool(in_well),
                                                   "below_bound_n_sub1": below,
                                                   "reference_4x_n_sub": reference,
                                                   "wall_penetration_sigma": pen,
                                                   "chosen_converged": bool(chosen_converged),
                                                   "below_bound_failed": bool(below_failed)})]

    return out


@register(GROUP, quick=True)
def adhesion_70_substep(ad_w=70.0, pull=0.6, dem_n_lbm=100_000) -> _Record:
    """Ad_w = 70 below and at the n_sub bound: the DEM engineer's single-sphere case
    (:func:`solver.verification.dem.hard_case_run`: A132 = 18.7e-21 J, d = 5 µm, the paper's LBM
    step at d/δx = 10, vacuum) of a particle held in the primary minimum against a pull of
    ``pull`` F_a (its equilibrium sits where the DLVO force is stiffest, ≈ 1070 N/m), run
    ``dem_n_lbm`` LBM steps at the paper's n_sub = 1 (ω δt ≈ 2.9 > 2) and at the solver's
    chosen n_sub (DLVO-curvature bound). Pass: n_sub = 1 is unstable (energy growth above 1e-3 of
    the well depth, or thrown out of the well ζ > 2.4σ) and the chosen n_sub is stable. Not
    reduced (one sphere: the paper's full horizon is cheap)."""
    from .dem import hard_case_run, lbm_dt, stokes_coeff, HARD_HAMAKER
    # below the bound vs at the chosen n_sub (single sphere, paper LBM step)
    fa = _dlvo.max_adhesion_force("wall", HARD_HAMAKER, 5e-6)
    v = fa / (ad_w * stokes_coeff())
    n_sub, reason = choose_n_sub(ad_w, lbm_dt(), 5e-6, v, hamaker_wall=HARD_HAMAKER)
    t0 = time.perf_counter()
    at = hard_case_run(n_sub, pull=pull, n_lbm=dem_n_lbm)
    below = hard_case_run(1, pull=pull, n_lbm=dem_n_lbm)
    wall = time.perf_counter() - t0

    def stable(r):
        return bool(r["finite"] and r["zeta_max_sigma"] < 2.4 and r["energy_growth_J"] <= 1e-3 * r["depth_J"])

    ok = stable(at) and not stable(below)
    out = [Record(f"adhesion70_pull{pull:g}_nsub", at["energy_growth_J"] / at["depth_J"], 0.0, 1e-3,
                      "energy growth / well depth at chosen n_sub", ok,
                      {"n_sub": n_sub, "n_sub_reason": reason, "n_lbm": dem_n_lbm,
                       "at_chosen": at, "stable_at_chosen": stable(at),
                       "n_sub1": below, "stable_at_n_sub1": stable(below),
                       "n_sub1_energy_growth_over_depth": below["energy_growth_J"] / below["depth_J"]
                       if below["finite"] else math.inf, "wall_s": wall})]
    return out[0]


# ---------------------------------------------------------------------------------------------
# 2.–5. fastest, densest, tightest, TRT τ = 0.51
# ---------------------------------------------------------------------------------------------
@register(GROUP, quick=False)
def stokes_084(St=0.84, phi=0.1, steps=3000, seed=2, resolution=10, h_d=2.0, l_d=10.0,
               coarse_resolution=5) -> list[_Record]:
    """St = 0.84 (fastest of the paper; ⟨v⟩ = 0.43 m/s). The lattice Mach number of the Poiseuille
    peak 1.5⟨v⟩ grows as δx (δt ∝ δx²): at d/δx = 10 it is 0.094 (runs), at d/δx = 5 it would be
    0.19 > 0.1, so that scene is refused (second record, reason naming St).

    Reduced: d/δx = 10 but h/d = 2, l/d = 10, ``steps`` = 3000 (≈ 12 D̄); full: h/d = 15, l/d = 20,
    D̄ = 200."""
    sc = Scene(St=St, phi=phi, resolution=resolution, h_d=h_d, l_d=l_d, stop_D=1e6, health_every=20)
    res = _run_monitored(sc, seed, steps)
    return [_trial_record("St0.84_trial", res),
            _refusal("St0.84_coarse_refused",
                     lambda: Scene(St=St, phi=phi, resolution=coarse_resolution, h_d=h_d, l_d=l_d),
                     "St")]


@register(GROUP, quick=False)
def densest(phi=0.36, w_d=1.8, steps=8000, seed=3, reduced=None) -> _Record:
    """φ̄ = 0.36 (densest of the paper, the injection cap), St = 0.1, w/d = 1.8.

    Reduced: d/δx = 5, h/d = 4, l/d = 10, ``steps`` = 8000 (≈ 14 D̄: the first particles reach the outlet); full: paper cell to
    D̄ = 200. Many contacts at once: n_sub from the contact-time bound."""
    red = dict(REDUCED, **(reduced or {}))
    sc = Scene(phi=phi, w_d=w_d, stop_D=1e6, **red)
    return _trial_record("phi0.36_trial", _run_monitored(sc, seed, steps))


@register(GROUP, quick=False)
def tightest(w_d=1.2, phi=0.2, steps=8000, seed=4, reduced=None) -> _Record:
    """w/d = 1.2 (tightest of the paper; the ridged gap w = 1.2 d leaves 0.2 d), St = 0.1,
    φ̄ = 0.2 (clogs fast: particles jam against the ridges).

    Reduced: d/δx = 5 (w = 6 nodes), h/d = 4, l/d = 10, ``steps`` = 8000; full: paper cell to
    D̄ = 200 or clog."""
    red = dict(REDUCED, **(reduced or {}))
    sc = Scene(phi=phi, w_d=w_d, stop_D=1e6, **red)
    return _trial_record("w1.2_trial", _run_monitored(sc, seed, steps))


@register(GROUP, quick=True)
def trt_tau051(tau=0.51, phi=0.2, steps=12000, seed=5, reduced=None) -> list[_Record]:
    """TRT (Λ = 3/16) at τ = 0.51 (ν* = 1/300: 50× the steps of τ = 1 per D̄), St = 0.1, φ̄ = 0.2;
    and τ = 0.5 refused (reason naming tau).

    Reduced: d/δx = 5, h/d = 4, l/d = 10, ``steps`` = 12000 LBM steps (only ≈ 0.5 D̄: the particles
    injected travel ≈ 0.5 d); full: paper cell to D̄ = 200 (≈ 6·10⁶ steps at d/δx = 10)."""
    red = dict(REDUCED, **(reduced or {}))
    sc = Scene(collision="trt", tau=tau, phi=phi, stop_D=1e6, **red)
    res = _run_monitored(sc, seed, steps)
    return [_trial_record("trt_tau0.51_trial", res),
            _refusal("trt_tau0.5_refused", lambda: Scene(collision="trt", tau=0.5, **red), "tau")]


# ---------------------------------------------------------------------------------------------
# 6. contact across the periodic y boundary
# ---------------------------------------------------------------------------------------------
def _two_sphere_box(y0, dy_nodes, shape, resolution, d, v_app, hamaker_pair, n_sub, steps):
    """Two spheres approaching each other along y at ±v_app, centres at y0 and y0 + 2R + gap
    (wrapped into [0, h)), in a periodic fluid box at rest; returns the trajectory (y relative
    separation, minimum image) and the diagnostics."""
    dx = d / resolution
    units = LatticeUnits(dx, lattice_time_step(d, resolution, 1e-6, 1.0), 1000.0)
    nx, ny, nz = shape
    h = ny * dx
    R = d / 2
    mat = Material()
    gap = 0.05 * d
    ya = (y0 + dy_nodes * dx) % h
    yb = (ya + 2 * R + gap) % h
    pos = np.array([[0.5 * nx * dx, ya, 0.5 * nz * dx], [0.5 * nx * dx, yb, 0.5 * nz * dx]])
    vel = np.array([[0.0, v_app, 0.0], [0.0, -v_app, 0.0]])
    st = make_state(pos, R, 3.5 * 1000.0, velocity=vel)
    # a constant push together (the Stokes drag at v_app) keeps them pressed into contact
    f_push = 3.0 * math.pi * 1000.0 * 1e-6 * d * v_app
    push = np.array([[0.0, f_push, 0.0], [0.0, -f_push, 0.0]])
    sysm = CoupledSystem.periodic_box(shape, units, st, params=DEMParams(mat, 0.0, hamaker_pair),
                                      n_sub=n_sub, extra_force=lambda _s: push)
    m0 = sysm.fluid.total_mass()
    sep, ov_max, p_y = [], 0.0, []
    for _ in range(steps):
        sysm.step(1)
        s = sysm.state
        dyv = s.position[1, 1] - s.position[0, 1]
        dyv -= h * np.round(dyv / h)
        sep.append(dyv)
        ov_max = max(ov_max, (2 * R - abs(dyv)) / d)
        p_y.append(float((s.mass * s.velocity[:, 1]).sum()))
    s = sysm.state
    return {"sep": np.array(sep), "overlap_max_d": ov_max,
            "mass_drift": abs(sysm.fluid.total_mass() / m0 - 1.0),
            "finite": bool(np.all(np.isfinite(s.position)) and np.all(np.isfinite(s.velocity))),
            "v_after": s.velocity[:, 1].tolist(), "ya": ya, "yb": yb, "p_y": np.array(p_y),
            "h": h, "dt": units.dt_si}


@register(GROUP, quick=True)
def periodic_y_contact(resolution=5, shape=(15, 15, 15), v_app=0.02, A131=10e-21, steps=400,
                       d=5e-6) -> _Record:
    """Two spheres colliding head-on in y across the periodic y boundary (y = 0 ≡ h) in a periodic
    fluid box at rest — started 0.05 d apart at ±v_app and pressed together by a constant force
    equal to the Stokes drag at v_app, so they meet and stay in contact — with the DLVO pair
    attraction on (A131 = 10e-21 J), against the same collision in
    the middle of the box (shifted by an integer number of nodes, so the discrete system is the
    same up to the translation). Pass: the separations of the two runs agree to 1e-9 d at every
    step (the periodic image finds the contact), overlap < 5 % d, contact happened (separation
    fell below 2R), no NaN, fluid mass drift ≤ 1e-6.

    Reduced: d/δx = 5, box 3 d, ``steps`` = 400 LBM steps, v_app = 0.02 m/s (St-scale 0.04); full:
    the same collision inside the paper cell at d/δx = 10."""
    dx = d / resolution
    mat = Material()
    v = 2 * v_app
    tc = min(1e9, 2.868 * ((0.25 * sphere_mass(3.5e3, d / 2)) ** 2 / (0.25 * d * mat.y_eff ** 2 * v)) ** 0.2)
    dt = lattice_time_step(d, resolution, 1e-6, 1.0)
    n_sub, reason = choose_n_sub(0.0, dt, d, v, hamaker_pair=A131, material=mat)
    t0 = time.perf_counter()
    ny = shape[1]
    # wrapped: sphere A just below y = h, B across the boundary near y = 0
    wrap = _two_sphere_box((ny - 5) * dx, 0, shape, resolution, d, v_app, A131, n_sub, steps)
    mid = _two_sphere_box((ny - 5) * dx, -(ny // 2), shape, resolution, d, v_app, A131, n_sub, steps)
    wall = time.perf_counter() - t0
    diff = float(np.max(np.abs(wrap["sep"] - mid["sep"]))) / d
    crossed = (wrap["ya"] + 0.5 * d + 0.1 * d) > wrap["h"] - 1e-15 or wrap["yb"] < wrap["ya"]
    touched = bool(np.min(wrap["sep"]) < d)
    ok = (diff <= 1e-9 and wrap["overlap_max_d"] < OVERLAP_MAX_D and touched and wrap["finite"]
          and wrap["mass_drift"] <= 1e-6 and bool(crossed))
    return Record("periodic_y_contact", diff, 0.0, 1e-9, "max |Δ separation| wrapped vs interior / d",
                  ok, {"n_sub": n_sub, "n_sub_reason": reason, "overlap_max_d": wrap["overlap_max_d"],
                       "min_separation_d": float(np.min(wrap["sep"])) / d, "contacted": touched,
                       "across_boundary": bool(crossed), "y_a_over_h": wrap["ya"] / wrap["h"],
                       "y_b_over_h": wrap["yb"] / wrap["h"], "mass_drift": wrap["mass_drift"],
                       "v_after_wrapped": wrap["v_after"], "v_after_interior": mid["v_after"],
                       "momentum_y_drift": float(np.ptp(wrap["p_y"])),
                       "hertz_contact_time_s": tc, "dt_lbm_s": dt, "wall_s": wall,
                       "reduced": f"d/δx={resolution}, box {shape}, {steps} steps"})


# ---------------------------------------------------------------------------------------------
# 7. a contact at the moment of outlet removal
# ---------------------------------------------------------------------------------------------
@register(GROUP, quick=True)
def outlet_contact(resolution=5, shape=(15, 15, 20), v=0.02, overlap_d=0.004, A131=10e-21,
                   steps_after=200, d=5e-6) -> _Record:
    """Two spheres in contact (overlap ``overlap_d`` d, pair DLVO on) moving together in +z, the
    leading one a nanometre before the outlet z = l, in a periodic fluid box: the leader is
    removed in the first LBM step while its contact (and tangential-history slot) is live.
    Pass: right after the removal the follower feels no DEM force from the removed particle
    (its interaction force is exactly 0: no wall or other particle in reach) and holds no history
    slot naming it; after :meth:`CoupledSystem.compact` and ``steps_after`` further steps the
    state is finite, no overlap, the fluid mass drift ≤ 1e-6 and the follower's speed stays
    below 2 v (no kick).

    Reduced: d/δx = 5, box 3 × 3 × 4 d; full: the same event at the paper cell's outlet."""
    from solver.dem.state import EMPTY
    dx = d / resolution
    units = LatticeUnits(dx, lattice_time_step(d, resolution, 1e-6, 1.0), 1000.0)
    nx, ny, nz = shape
    l = nz * dx
    R = d / 2
    mat = Material()
    n_sub, reason = choose_n_sub(0.0, units.dt_si, d, v, hamaker_pair=A131, material=mat)
    zA = l - 1e-9
    zB = zA - (2 * R - overlap_d * d)
    pos = np.array([[0.5 * nx * dx, 0.5 * ny * dx, zA], [0.5 * nx * dx, 0.5 * ny * dx, zB]])
    st = make_state(pos, R, 3.5e3, velocity=[[0, 0, v], [0, 0, v]])
    t0 = time.perf_counter()
    sysm = CoupledSystem.periodic_box(shape, units, st, params=DEMParams(mat, 0.0, A131), n_sub=n_sub)
    m0 = sysm.fluid.total_mass()
    sysm.dem._ensure_forces()
    f_contact0 = float(sysm.state.force[1, 2])
    hist_before = int(np.sum(sysm.state.hist_partner[0] == 1))
    removed = sysm.step(1)
    s = sysm.state
    f_after = float(np.abs(s.force[1]).max())
    hist_left = int(np.sum(s.hist_partner[0] == 1)) + int(np.sum(s.hist_partner[1] == 0))
    n_drop = sysm.compact()
    vmax = 0.0
    for _ in range(steps_after):
        sysm.step(1)
        vmax = max(vmax, float(np.abs(sysm.state.velocity).max()))
    s = sysm.state
    finite = bool(np.all(np.isfinite(s.position)) and np.all(np.isfinite(s.velocity)))
    drift = abs(sysm.fluid.total_mass() / m0 - 1.0)
    wall = time.perf_counter() - t0
    ok = (list(removed) == [0] and f_after == 0.0 and hist_left == 0 and n_drop == 1 and s.n == 1
          and finite and drift <= 1e-6 and vmax < 2 * v and f_contact0 < 0.0)
    return Record("outlet_contact", f_after, 0.0, 0.0, "N (follower's DEM force after removal)", ok,
                  {"n_sub": n_sub, "n_sub_reason": reason, "removed": [int(i) for i in removed],
                   "contact_force_before_N": f_contact0, "history_slots_before": hist_before,
                   "history_slots_left": hist_left, "follower_speed_max_over_v": vmax / v,
                   "mass_drift": drift, "finite": finite, "overlap_max_d": overlap_d,
                   "wall_s": wall, "reduced": f"d/δx={resolution}, box {shape}"})


# ---------------------------------------------------------------------------------------------
# 8. injection into a nearly full region
# ---------------------------------------------------------------------------------------------
def _paper_region(sc: Scene):
    from solver.trial.injection import InjectionRegion
    cell = sc.cell()
    dx = sc.derived["dx_si"]
    return InjectionRegion.channel(cell.w_lu * dx, cell.a_lu * dx, cell.ny * dx, cell.nz * dx,
                                   cell.ridge_boxes * dx)


def _probe_nearly_full(sc: Scene, phi, seed, n_holes=1):
    """Fill ``sc``'s injection region to ``phi`` by random sequential addition, take ``n_holes``
    random particles out (the region is then nearly full: that many short of the target, the
    free space scattered), and call ``inject`` again with its default attempt bound."""
    reg = _paper_region(sc)
    R = 0.5 * sc.d
    vp = float(sphere_volume(R))
    rng = np.random.default_rng(seed)
    full = inject(np.zeros((0, 3)), R, reg, phi, rng)
    keep = np.ones(full.n_inserted, dtype=bool)
    keep[rng.choice(full.n_inserted, size=n_holes, replace=False)] = False
    pos0 = full.positions[keep]
    phi0 = region_solid_fraction(pos0, R, reg)
    t0 = time.perf_counter()
    r = inject(pos0, R, reg, phi, rng)
    wall = time.perf_counter() - t0
    allp = np.concatenate([pos0, r.positions])
    pp, _, pw, _ = _health.max_overlaps(allp, R, reg.h, reg.x_lo, reg.x_hi, reg.obstacles)
    n_missing = max(0, int(math.ceil((phi * reg.volume - phi0 * reg.volume) / vp)))
    max_attempts = 1000 + 500 * n_missing
    ok = (pp <= 0.0 and pw <= 0.0 and r.attempts <= max_attempts
          and r.phi_achieved <= phi + 0.5 * vp / reg.volume + 1e-12
          and (r.saturated == ("nearly full" in r.message))
          and (r.saturated or phi * reg.volume - r.phi_achieved * reg.volume < 0.5 * vp))
    return ok, {"w_d": sc.w_d, "fill_n": full.n_inserted, "fill_phi": full.phi_achieved,
                "fill_attempts": full.attempts, "holes": n_holes, "phi_before": phi0,
                "n_inserted": r.n_inserted, "phi_after": r.phi_achieved, "attempts": r.attempts,
                "max_attempts": max_attempts, "saturated": r.saturated, "message": r.message,
                "overlap_pair_d": pp / sc.d, "overlap_wall_d": pw / sc.d, "wall_s": wall}


@register(GROUP, quick=True)
def injection_probe(phi=PHI_CAP, seed=6, w_ds=(1.8, 1.2)) -> list[_Record]:
    """Injection into a nearly full region, φ̄ = 0.36 (the cap), without a trial: in the paper's
    injection region (h/d = 15, l/d = 20: slab 2 d long) at each w/d of ``w_ds``, filled to 0.36
    by random sequential addition with the default attempt bound (which may itself stop short:
    RSA near jamming), one random particle taken out, one ordinary ``inject`` call. Pass: it ends
    within its attempt bound, inserts only non-overlapping particles (pairs, walls, ridges),
    does not overshoot the target by half a particle, and either reaches the target or reports
    "nearly full" (saturated). Nothing reduced; no DEM step, so no n_sub."""
    out = []
    for k, w in enumerate(w_ds):
        ok, det = _probe_nearly_full(Scene(w_d=w, phi=phi), phi, seed + 100 * k)
        out.append(Record(f"injection_nearly_full_probe_w{w:g}",
                          max(det["overlap_pair_d"], det["overlap_wall_d"]), 0.0, 0.0,
                          "max overlap / d of the injected set", ok, {**det, "n_sub": None,
                          "n_sub_reason": "no DEM step (injection only)"}))
    return out


@register(GROUP, quick=False)
def injection_nearly_full(phi=PHI_CAP, prefill_attempts=200_000, steps=3000, seed=6,
                          reduced=None) -> _Record:
    """A trial at φ̄ = 0.36 whose injection region is prefilled (random sequential addition,
    ``prefill_attempts`` draws) before the first step, run ``steps`` steps: its own injections run
    into the nearly full region (the trial doubles its interval while saturated); it must run
    bounded as the other cases (the no-trial probe is :func:`injection_probe`). Reduced: d/δx =
    5, h/d = 4, l/d = 10 (slab 1 d long), 3000 steps; full: the paper cell to D̄ = 200."""
    red = dict(REDUCED, **(reduced or {}))
    sc = Scene(phi=phi, stop_D=1e6, **red)
    info = {}

    def prep(trial):
        rng = np.random.default_rng(seed + 1000)
        r = inject(np.zeros((0, 3)), trial.R, trial.region, phi, rng, max_attempts=prefill_attempts)
        v = trial.system.local_fluid_velocity_si(r.positions, trial.R)
        trial.system.add_particles(make_state(r.positions, trial.R, sc.material().density, velocity=v))
        info["prefill_phi"] = r.phi_achieved
        info["prefill_n"] = r.n_inserted

    res = _run_monitored(sc, seed, steps, prep)
    return _trial_record("injection_nearly_full_trial", res, info)


# ---------------------------------------------------------------------------------------------
# 9. a body force above the lattice Mach bound
# ---------------------------------------------------------------------------------------------
@register(GROUP, quick=True)
def mach_refusal(St=2.0, resolution=10, G_factor=2.0) -> list[_Record]:
    """Body forces whose Poiseuille peak 1.5⟨v⟩ would exceed lattice Mach 0.1, refused before any
    step: (a) St = 2 at the paper's d/δx = 10 (Ma = 0.22; reason names St); (b) the same scene
    given by its pressure gradient G (G_factor × the G of St = 0.84 at d/δx = 10, which sits at
    Ma = 0.094; reason names G); (c) the Fluid itself given a target velocity above the bound
    (reason names u_target). Nothing is reduced: refusal costs no step."""
    from solver.lbm.fluid import Fluid
    g084 = Scene(St=0.84, resolution=resolution, h_d=2.0, l_d=10.0).derived["G_si"]
    return [
        _refusal("mach_St_refused", lambda: Scene(St=St, resolution=resolution, h_d=2.0, l_d=10.0), "St"),
        _refusal("mach_G_refused", lambda: Scene(G=G_factor * g084, St=None, resolution=resolution,
                                                 h_d=2.0, l_d=10.0), "G"),
        _refusal("mach_fluid_refused", lambda: Fluid((4, 4, 4), 1.0, body_force=(0, 0, 1e-3),
                                                     u_target=0.1), "u_target"),
    ]
