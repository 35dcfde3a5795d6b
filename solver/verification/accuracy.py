"""Speed against error: the error of each verification case that matters for clogging,
and the cost of the configuration, over resolution d/δx, collision operator/τ and precision.

One public function per case, each ``(resolution, collision, tau, precision) -> dict`` (the
particle cases also take ``radius_offset_lu``, ΔR in δx: the calibrated hydrodynamic radius,
:func:`run_calibrated`) with the signed ``error`` in the verification case's own definition (and ``error_units``), ``value``,
``reference``, ``tolerance``, ``passed`` and scalar ``details``. Each calls the existing
verification function (nothing is re-implemented here):

* :func:`sphere_drag_error` — :func:`solver.verification.sphere_array.sphere_drag` (simple cubic array at
  c = 0.125 vs Zick & Homsy): error = K/K_ZH − 1 (relative).
* :func:`poiseuille_error` — :func:`solver.verification.lbm.poiseuille`, channel width
  w = round(1.8 d/δx) nodes (the test cell's w/d = 1.8): error = ⟨u⟩/(G w²/12ρν) − 1 (relative).
* :func:`lubrication_error` — :func:`solver.verification.coupled.figure3b_lubrication`
  (figure 3b, REDUCED: the quick case's 6d × 3d × 3d box, start 1d apart, Re_p = 0.4, ζ/d ∈
  {0.01, 0.05, 0.1, 0.2, 0.5}; the paper's box is 10d × 5d × 5d): error = the worst signed
  relative error of F/F_St against Stokes + (2.11), η_e/d = 0.034 (relative).
* :func:`equilibrium_error` — :func:`solver.verification.coupled.figure4_in_fluid` (figure 4 in
  fluid, REDUCED: 3d periodic box and 40 µs instead of 5d and 80 µs): error = ζ/σ − 0.66
  (absolute, in σ; tolerance 0.01σ).
* :func:`no_rebound_error` — :func:`solver.verification.coupled.figure3a_rebound` (figure 3a,
  St_B = 0.4, REDUCED: 6d × 3d × 3d box, spheres 2d apart, 2 viscous times after contact instead
  of 10d × 5d × 5d, 3d, 3): error = max gap after contact / d (absolute; 0 = no rebound,
  tolerance 0.01 d). Refused when the approach velocity's lattice Mach number exceeds the bound
  (:func:`solver.lbm.fluid.check_mach`): the velocity is fixed physically, so it grows in lattice
  units as δt ∝ ν*δx² grows.

Cost: :func:`step_cost` times coupled LBM steps of the paper's test cell (w/d 1.8, h/d 15, l/d
20, 5 ridges, St 0.1) filled at φ̄ = 0.2 (:func:`solver.coupling.bench._fill`), and projects the
paper's reference trial (D̄ = 200): steps = D̄ d/(⟨v⟩ δt) (``lbm_steps_estimate`` of
:func:`solver.trial.derive.derive`, δt = ν* δx²/ν) × seconds per step. A configuration the Scene
refuses (lattice Mach bound) is recorded as refused, not raised.

:func:`run_accuracy` runs the grid (errors and/or cost separately, so the cost can be re-timed
alone from earlier errors) and returns flat records; :func:`tier_budgets` turns them into the
error budget and cost of each fidelity tier. Errors are deterministic; the cost depends on the
machine, its load and the Numba thread count (recorded). No I/O here.
"""
from __future__ import annotations

import time

import numba
import numpy as np

from solver import fidelity as _fidelity
from solver.errors import ParameterError
from solver.lbm.fluid import check_mach, check_tau

CASES = ("sphere_drag", "poiseuille", "lubrication", "equilibrium", "no_rebound")
RESOLUTIONS = (5, 6, 8, 10, 12)
COLLISIONS = (("bgk", 1.0), ("trt", 0.8), ("trt", 1.5), ("trt", 2.0))
PRECISIONS = ("f32", "f64")
QUICK_RESOLUTIONS = (6, 10)
QUICK_COLLISIONS = (("bgk", 1.0), ("trt", 1.5))
QUICK_PRECISIONS = ("f64",)
QUICK_CASES = ("sphere_drag", "poiseuille")
#: fidelity tiers (the scene's ``fidelity``, :data:`solver.fidelity.TIERS`):
#: name -> (resolution, collision, tau, precision)
TIERS = {name: (n["resolution"], n["collision"], float(n["tau"]), n["precision"])
         for name, n in _fidelity.TIERS.items()}
#: the reference trial of the cost projection (paper §3.1; docs/design.md §3)
REFERENCE_TRIAL = {"w_d": 1.8, "St": 0.1, "h_d": 15.0, "l_d": 20.0, "stop_D": 200.0}
COST_PHI = 0.2
_DTYPES = {"f64": np.float64, "f32": np.float32}


def _check(resolution, collision, tau, precision):
    if not (isinstance(resolution, (int, np.integer)) and resolution >= 4):
        raise ParameterError("resolution", f"d/δx must be an integer ≥ 4, got {resolution!r}")
    if collision not in ("bgk", "trt"):
        raise ParameterError("collision", f"must be 'bgk' or 'trt', got {collision!r}")
    if precision not in _DTYPES:
        raise ParameterError("precision", f"must be 'f64' or 'f32', got {precision!r}")
    check_tau(tau)


def _scalars(d: dict) -> dict:
    """The scalar (JSON-friendly, short) entries of a details dict."""
    out = {}
    for k, v in d.items():
        if isinstance(v, (bool, np.bool_)):
            out[k] = bool(v)
        elif isinstance(v, (int, np.integer)):
            out[k] = int(v)
        elif isinstance(v, (float, np.floating)):
            out[k] = float(v)
        elif isinstance(v, str) and len(v) < 200:
            out[k] = v
    return out


def _result(error, units, rec, t0, **details) -> dict:
    det = _scalars(rec.details)
    det.update(details)
    det["numba_threads"] = int(numba.get_num_threads())
    return {"error": float(error), "error_units": units, "value": float(rec.value),
            "reference": float(rec.reference), "tolerance": float(rec.tolerance),
            "passed": bool(rec.passed), "verification_case": rec.name,
            "wall_s": time.perf_counter() - t0, "details": det}


# ---------------------------------------------------------------------------------------------
# the cases
# ---------------------------------------------------------------------------------------------
def sphere_drag_error(resolution: int, collision: str = "bgk", tau: float = 1.0,
                      precision: str = "f64", c: float = 0.125, radius_offset_lu: float = 0.0) -> dict:
    """Zick & Homsy sphere-array drag at solid fraction ``c`` (:func:`solver.verification.sphere_array.sphere_drag`, full size):
    error = K/K_ZH − 1 (relative, signed; the verification tolerance is 5 %). The steady-state
    criterion is 1e-7 relative per 100 steps for f64, 1e-6 for f32 (whose round-off keeps U from
    settling further; K changes by < 1e-5 between the two)."""
    from .sphere_array import sphere_drag
    _check(resolution, collision, tau, precision)
    t0 = time.perf_counter()
    rec = sphere_drag(c, int(resolution), tau, collision, dtype=_DTYPES[precision],
                      rtol_steady=1e-7 if precision == "f64" else 1e-6, max_steps=200_000,
                      radius_offset=radius_offset_lu)
    return _result(rec.details["rel_error"], "relative", rec, t0, c=c)


def poiseuille_width(resolution: int) -> int:
    """Channel width in nodes of the test cell at w/d = 1.8 (as :func:`solver.lbm.geometry.test_cell`
    rounds it): round(1.8 d/δx)."""
    return int(round(REFERENCE_TRIAL["w_d"] * resolution))


def poiseuille_error(resolution: int, collision: str = "bgk", tau: float = 1.0,
                     precision: str = "f64") -> dict:
    """Plane Poiseuille flow (:func:`solver.verification.lbm.poiseuille`) at the test cell's width w = round(1.8 d/δx) δx:
    error = ⟨u⟩/(G w²/(12ρν)) − 1 (relative, signed; verification tolerance 1 %). Steady-state
    criterion 1e-10 per 1000 steps (f64), 1e-7 (f32)."""
    from .lbm import poiseuille
    _check(resolution, collision, tau, precision)
    t0 = time.perf_counter()
    w = poiseuille_width(resolution)
    rec = poiseuille(w, tau, collision, dtype=_DTYPES[precision],
                     rtol_steady=1e-10 if precision == "f64" else 1e-7, max_steps=200_000)
    return _result(rec.value / rec.reference - 1.0, "relative", rec, t0, width=w)


def lubrication_error(resolution: int, collision: str = "bgk", tau: float = 1.0,
                      precision: str = "f64", radius_offset_lu: float = 0.0) -> dict:
    """Two-sphere approach force vs Stokes + (2.11) (figure 3b), on the reduced set-up of the
    quick verification case (6d × 3d × 3d, start 1d apart, Re_p 0.4, ζ/d ∈ {0.01, 0.05, 0.1, 0.2,
    0.5}): error = the worst signed relative error of F/F_St over those ζ (tolerance 10 %)."""
    from .coupled import figure3b_lubrication
    _check(resolution, collision, tau, precision)
    t0 = time.perf_counter()
    recs = figure3b_lubrication(resolution=int(resolution), box_d=(6, 3, 3), re_p=0.4, zeta0_d=1.0,
                                zetas_d=(0.01, 0.05, 0.1, 0.2, 0.5), tau=tau, collision=collision,
                                precision=precision, radius_offset_lu=radius_offset_lu)
    worst = recs[-1]
    per = {f"rel_error_zeta{r.details['zeta_over_d']:g}d": float(r.details["rel_error"])
           for r in recs[:-1]}
    return _result(worst.value, "relative", worst, t0, **per)


def equilibrium_error(resolution: int, collision: str = "bgk", tau: float = 1.0,
                      precision: str = "f64", radius_offset_lu: float = 0.0) -> dict:
    """DLVO–hydrodynamic equilibrium (figure 4 in fluid), reduced: 3d periodic box, 40 µs (the
    quick verification case; the paper's box is 5d): error = ζ/σ − 0.66 (absolute, in σ;
    tolerance 0.01σ, and the record also requires a settled tail)."""
    from .coupled import figure4_in_fluid
    _check(resolution, collision, tau, precision)
    t0 = time.perf_counter()
    rec = figure4_in_fluid(resolution=int(resolution), box_d=3, t_end=40e-6, tau=tau,
                           collision=collision, precision=precision,
                           radius_offset_lu=radius_offset_lu)
    return _result(rec.value - rec.reference, "sigma (absolute)", rec, t0)


def no_rebound_approach_mach(resolution: int, tau: float, st_b: float = 0.4) -> float:
    """Lattice velocity (δx/δt) of the figure-3a approach: u = 9 St_B ν/((ρ_p/ρ_f) d) (St_B's
    definition, §2.3) in units of δx/δt = ν/(ν* δx)."""
    from .coupled import RHO_RATIO, NU, D, scene_units
    du = 9.0 * st_b * NU / (RHO_RATIO * D)
    u = scene_units(D, int(resolution), tau=tau)
    return du * u.dt_si / u.dx_si


def no_rebound_error(resolution: int, collision: str = "bgk", tau: float = 1.0,
                     precision: str = "f64", radius_offset_lu: float = 0.0) -> dict:
    """No rebound at St_B = 0.4 (figure 3a), reduced as the quick verification case (6d × 3d × 3d,
    2d apart, 2 viscous times after contact): error = max gap after contact / d (absolute;
    tolerance 0.01 d). Refused (ParameterError) when the approach velocity exceeds the lattice
    Mach bound; a measured failure (RuntimeError) when the push calibration ends with St_B outside
    the case's 0.4 ± 10 %, since the gap is then that of another collision (at d/δx 6, calibrated
    radius, TRT τ 0.8: a gap of 0.05 d at St_B 0.43 against none at 0.36)."""
    from .coupled import figure3a_rebound
    _check(resolution, collision, tau, precision)
    check_mach(no_rebound_approach_mach(resolution, tau), "approach velocity (St_B = 0.4)")
    t0 = time.perf_counter()
    rec = figure3a_rebound(resolution=int(resolution), box_d=(6, 3, 3), sep0_d=2.0,
                           after_viscous_times=2.0, tau=tau, collision=collision,
                           precision=precision, radius_offset_lu=radius_offset_lu)
    st, target, tol = rec.details["St_B"], rec.details["St_B_target"], rec.details["St_B_tol_rel"]
    if abs(st / target - 1.0) > tol:
        raise RuntimeError(f"St_B {st:.3g} after {len(rec.details['calibration']) - 1} push "
                           f"calibration runs, outside the case's {target:g} ± {tol:.0%}")
    return _result(rec.value, "d (absolute)", rec, t0)


CASE_FUNCTIONS = {"sphere_drag": sphere_drag_error, "poiseuille": poiseuille_error,
                  "lubrication": lubrication_error, "equilibrium": equilibrium_error,
                  "no_rebound": no_rebound_error}
ERROR_UNITS = {"sphere_drag": "relative", "poiseuille": "relative", "lubrication": "relative",
               "equilibrium": "sigma (absolute)", "no_rebound": "d (absolute)"}
#: one-line error definition per case (for tables and the generated page)
DEFINITIONS = {
    "sphere_drag": "K/K_ZH − 1 at c = 0.125 (simple cubic array, full size)",
    "poiseuille": "⟨u⟩/(G w²/12ρν) − 1, w = round(1.8 d/δx) nodes",
    "lubrication": "worst of F/F_St ÷ (1 + F_lub/F_St) − 1 over ζ/d ∈ {0.01, 0.05, 0.1, 0.2, 0.5} "
                   "(reduced: 6d × 3d × 3d, start 1d, Re_p 0.4)",
    "equilibrium": "ζ/σ − 0.66 (reduced: 3d box, 40 µs)",
    "no_rebound": "max gap after contact / d at St_B = 0.4 (reduced: 6d × 3d × 3d, 2d apart, "
                  "2 d²/ν after contact)",
}
TOLERANCES = {"sphere_drag": 0.05, "poiseuille": 0.01, "lubrication": 0.10, "equilibrium": 0.01,
              "no_rebound": 0.01}


# ---------------------------------------------------------------------------------------------
# cost
# ---------------------------------------------------------------------------------------------
def reference_scene(resolution: int, collision: str = "bgk", tau: float = 1.0,
                    precision: str = "f64", phi: float = COST_PHI):
    """The reference trial's Scene at this configuration (raises ParameterError if refused)."""
    from solver.trial.run import Scene
    return Scene(phi=phi, resolution=int(resolution), tau=float(tau), collision=collision,
                 precision=precision, **REFERENCE_TRIAL)


def reference_trial_steps(resolution: int, tau: float = 1.0) -> float:
    """LBM steps of the reference trial: D̄ d/(⟨v⟩ δt), δt = ν* δx²/ν, ν* = (τ − ½)/3 (docs/design.md §3)."""
    return float(reference_scene(resolution, "bgk", tau).derived["lbm_steps_estimate"])


def step_cost(resolution: int, collision: str = "bgk", tau: float = 1.0, precision: str = "f64",
              steps: int = 20, warm: int = 5, seed: int = 12345) -> dict:
    """Seconds per coupled LBM step on the test cell filled at φ̄ = 0.2 (median over ``steps``
    single timed steps after ``warm`` untimed ones, which include the compilation), and the
    projected reference-trial time. Raises ParameterError for a refused configuration."""
    from solver.coupling.bench import _fill
    from solver.trial.run import Trial
    _check(resolution, collision, tau, precision)
    sc = reference_scene(resolution, collision, tau, precision)
    tr = Trial(sc, seed)
    n = _fill(tr, COST_PHI)
    sysm = tr.system
    sysm.step(warm)
    ts = []
    for _ in range(steps):
        t0 = time.perf_counter()
        sysm.step(1)
        ts.append(time.perf_counter() - t0)
    sps = float(np.median(ts))
    n_steps = float(sc.derived["lbm_steps_estimate"])
    return {"seconds_per_step": sps, "seconds_per_step_mean": float(np.mean(ts)),
            "projected_trial_seconds": n_steps * sps, "lbm_steps_reference": n_steps,
            "n_particles": int(n), "n_sub": int(sysm.n_sub), "shape": list(sysm.fluid.shape),
            "threads": int(numba.get_num_threads()), "timed_steps": int(steps)}


# ---------------------------------------------------------------------------------------------
# the grid
# ---------------------------------------------------------------------------------------------
def grid(quick: bool = False):
    """Configurations (resolution, collision, tau, precision) of the sweep."""
    res = QUICK_RESOLUTIONS if quick else RESOLUTIONS
    col = QUICK_COLLISIONS if quick else COLLISIONS
    pre = QUICK_PRECISIONS if quick else PRECISIONS
    return [(r, c, t, p) for p in pre for c, t in col for r in res]


def _key(rec):
    return (rec["case"], int(rec["resolution"]), rec["collision"], float(rec["tau"]), rec["precision"])


def _costs(configs, steps, rounds, progress) -> dict:
    """{config: cost fields} from ``rounds`` round-robin passes of :func:`step_cost`."""
    out = {}
    for rnd in range(max(1, int(rounds))):
        for cfg in configs:
            row = out.setdefault(cfg, {"seconds_per_step": None, "projected_trial_seconds": None,
                                       "cost_refused": None, "cost_details": None})
            if row["cost_refused"]:
                continue
            try:
                c = step_cost(*cfg, steps=steps)
            except ParameterError as e:
                row["cost_refused"] = str(e)
                continue
            rounds_so_far = (row["cost_details"] or {}).get("seconds_per_step_rounds", []) \
                + [c["seconds_per_step"]]
            if row["seconds_per_step"] is None or c["seconds_per_step"] < row["seconds_per_step"]:
                row.update(seconds_per_step=c["seconds_per_step"],
                           projected_trial_seconds=c["projected_trial_seconds"],
                           cost_details={k: v for k, v in c.items()
                                         if k not in ("seconds_per_step", "projected_trial_seconds")})
            row["cost_details"]["seconds_per_step_rounds"] = rounds_so_far
            if progress:
                progress(f"cost round {rnd + 1} d/dx={cfg[0]} {cfg[1]} tau={cfg[2]:g} {cfg[3]}: "
                         f"{c['seconds_per_step']:.4g} s/step")
    return out


#: the cost fields of a record (reused from ``errors_from`` when ``cost=False``)
_COST_KEYS = ("seconds_per_step", "projected_trial_seconds", "cost_refused", "cost_details")


def _run_case(rec: dict, progress=None, **kw) -> None:
    """Run ``rec``'s case at its configuration (keyword arguments ``kw`` to the case function)
    and fill its error fields in place; a ParameterError is its refusal, a case that runs and
    breaks (FloatingPointError, RuntimeError: NaN, never reached contact, ...) a measured
    failure."""
    case, res, col, tau, pre = (rec["case"], rec["resolution"], rec["collision"], rec["tau"],
                                rec["precision"])
    try:
        r = CASE_FUNCTIONS[case](res, col, tau, pre, **kw)
        rec.update({k: r[k] for k in ("error", "error_units", "tolerance", "passed",
                                      "value", "reference", "wall_s", "details")})
    except ParameterError as e:
        rec["refused"] = str(e)
    except (FloatingPointError, RuntimeError) as e:
        rec["failed"] = f"{type(e).__name__}: {e}"
    if progress:
        progress(f"{case} d/dx={res} {col} tau={tau:g} {pre}"
                 + (f" dR={kw['radius_offset_lu']:+.4f}" if kw.get("radius_offset_lu") else "")
                 + f": {rec['error'] if rec['refused'] is None else rec['refused']}")


def run_accuracy(cases=None, quick: bool = False, errors: bool = True, cost: bool = True,
                 errors_from=None, configs=None, cost_steps: int = 20, cost_rounds: int = 2,
                 progress=None) -> list[dict]:
    """The sweep as a flat list of records, one per (case, configuration):
    {"case", "resolution", "collision", "tau", "precision", "error", "error_units", "tolerance",
    "passed", "refused", "seconds_per_step", "projected_trial_seconds", "cost_refused", ...}.

    ``cases``: subset of :data:`CASES` (default all; ``quick``: :data:`QUICK_CASES`).
    The cost is measured ``cost_rounds`` times, round-robin over all configurations (so a change
    of the machine's load over minutes hits every configuration alike), and the smallest median
    is kept (all rounds in ``cost_details``).
    ``errors=False`` leaves the error fields None unless ``errors_from`` (a list of earlier
    records) supplies them: then the errors are reused and only the cost is measured (with
    ``cost=True``), or with ``cost=False`` the earlier costs too. ``configs`` overrides :func:`grid`. ``progress(str)`` is called per item.
    A ParameterError of a case or of the cost is recorded as its refusal reason; a case that
    runs and breaks (FloatingPointError, RuntimeError) is recorded under ``failed``.
    """
    cases = tuple(cases) if cases else (QUICK_CASES if quick else CASES)
    for c in cases:
        if c not in CASE_FUNCTIONS:
            raise ParameterError("cases", f"unknown case {c!r}; allowed: {', '.join(CASES)}")
    configs = list(configs) if configs is not None else grid(quick)
    old = {}
    if errors_from is not None:
        for r in errors_from:
            old[_key(r)] = r
        errors = False
    out = []
    costs = _costs(configs, cost_steps, cost_rounds, progress) if cost else {}
    for (res, col, tau, pre) in configs:
        cost_row = costs.get((res, col, tau, pre)) or {
            "seconds_per_step": None, "projected_trial_seconds": None, "cost_refused": None,
            "cost_details": None}
        for case in cases:
            rec = {"case": case, "resolution": int(res), "collision": col, "tau": float(tau),
                   "precision": pre, "error": None, "error_units": ERROR_UNITS[case],
                   "tolerance": TOLERANCES[case], "passed": None, "refused": None, "failed": None}
            if errors:
                _run_case(rec, progress)
            elif old:
                prev = old.get(_key(rec))
                if prev is None:
                    rec["refused"] = "no error in --errors-from for this configuration"
                else:
                    for k, v in prev.items():
                        if cost and k in _COST_KEYS:
                            continue
                        rec[k] = v
            if cost or not old:
                rec.update(cost_row)
            out.append(rec)
    return out


#: configurations run with the calibrated radius (``clog bench accuracy --calibrated``): those at
#: ≤ 1/3 of the paper tier's projected trial (docs/speed-vs-error.md: 0.20, 0.34 and 0.71 h against
#: 2.35 h) whose nominal no-rebound error is within twice the paper tier's — the screening and
#: standard numerics and TRT τ 0.8 at d/δx 6 (TRT τ ≥ 1.5 rebounds: 0.032–0.061 d; calibrated it
#: rebounds more, 0.076 d at d/δx 8, measured 2026-12-25)
CALIBRATED_CANDIDATES = ((6, "bgk", 1.0, "f64"), (8, "bgk", 1.0, "f64"), (6, "trt", 0.8, "f64"))
#: the cases in which a particle's mapped radius enters (Poiseuille has none: its error is the
#: nominal configuration's whatever ΔR)
PARTICLE_CASES = ("sphere_drag", "lubrication", "equilibrium", "no_rebound")


def run_calibrated(offsets: dict, cases=PARTICLE_CASES, progress=None) -> list[dict]:
    """The particle cases with the calibrated hydrodynamic radius (issue 12's ``fast`` tier
    candidates): one record per (case, configuration) of ``offsets`` ({(resolution, collision,
    tau, precision): ΔR in δx}, the committed table's values, which the caller reads), in
    :func:`run_accuracy`'s record format plus ``hydrodynamic_radius: "calibrated"`` and
    ``radius_offset_lu``. No cost is measured: the mapping visits the nodes of a sphere
    ((R + ΔR)/R)³ larger in volume (1.17× at d/δx 8, ΔR 0.21 δx), a page that takes the nominal
    row's cost says so."""
    cases = tuple(cases)
    for c in cases:
        if c not in PARTICLE_CASES:
            raise ParameterError("cases", f"{c!r} has no particle to calibrate; allowed: "
                                          f"{', '.join(PARTICLE_CASES)}")
    out = []
    for (res, col, tau, pre), dr in offsets.items():
        _check(res, col, tau, pre)
        for case in cases:
            rec = {"case": case, "resolution": int(res), "collision": col, "tau": float(tau),
                   "precision": pre, "hydrodynamic_radius": "calibrated",
                   "radius_offset_lu": float(dr), "error": None, "error_units": ERROR_UNITS[case],
                   "tolerance": TOLERANCES[case], "passed": None, "refused": None, "failed": None}
            _run_case(rec, progress, radius_offset_lu=float(dr))
            out.append(rec)
    return out


def tier_budgets(records: list[dict], tiers: dict = TIERS) -> dict:
    """Error budget (max |error| per case) and cost of each tier from sweep records:
    {tier: {"resolution", "collision", "tau", "precision", "errors": {case: max |error|},
    "error_units": {case: units}, "seconds_per_step", "projected_trial_hours"}}. A tier whose
    configuration is missing from the records gets empty errors and None costs."""
    out = {}
    for name, (res, col, tau, pre) in tiers.items():
        rows = [r for r in records if (int(r["resolution"]), r["collision"], float(r["tau"]),
                                       r["precision"]) == (res, col, float(tau), pre)]
        errs, units = {}, {}
        for r in rows:
            if r.get("error") is not None:
                e = abs(float(r["error"]))
                errs[r["case"]] = max(e, errs.get(r["case"], 0.0))
                units[r["case"]] = r["error_units"]
        sps = [r["seconds_per_step"] for r in rows if r.get("seconds_per_step") is not None]
        pts = [r["projected_trial_seconds"] for r in rows if r.get("projected_trial_seconds") is not None]
        out[name] = {"resolution": res, "collision": col, "tau": tau, "precision": pre,
                     "errors": errs, "error_units": units,
                     "seconds_per_step": sps[0] if sps else None,
                     "projected_trial_hours": pts[0] / 3600.0 if pts else None}
    return out
