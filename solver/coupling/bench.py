"""Benchmark of the coupled step and of the "model only what a scene needs" switches
(docs/design.md §4.7) (``clog bench trial [--quick]``): not a test.

``run_benchmark(quick=False) -> list[dict]``, one row per measurement. The scene is the paper's
test cell (w/d 1.8, St 0.1, h/d 15, l/d 20, d/δx 10; ``quick``: d/δx 6, h/d 6, l/d 8) filled over
its whole length at φ̄ by the trial's own random insertion (particles start at the local fluid
velocity), then ``warm`` + ``steps`` coupled LBM steps.

* ``kind="breakdown"``, per φ̄ ∈ {0.05, 0.2, 0.36}: ms per LBM step per phase: ``lbm``,
  ``mapping`` (clear + ε build + scatter + PSM line flags, plus the gather), ``dem`` (n_sub
  sub-steps, contacts; no DLVO in this scene), ``dlvo`` (extra DEM time per LBM step when the same
  state runs with A132 = A131 = 2e-21 J at the same n_sub: DLVO kernels on); plus ``coupled_ms``
  (whole step), ``n_particles``, ``n_sub``.
* ``kind="bare_lbm"``: the same lattice, no particles (B = 0 everywhere), the LBM kernel alone:
  ``ms_per_step`` and MLUPS (fluid nodes), timed in the same process right after the breakdowns;
  ``ratio_coupled_over_bare_phi0.2`` = coupled step rate at φ̄ = 0.2 / bare rate (target ≥ 0.8).
* ``kind="switch"``, each measured with and without in the same run on the same state:
  ``name``, ``with_ms`` (the switch on: what the solver does), ``without_ms`` (the switch off),
  ``ratio`` = without_ms / with_ms (> 1: the switch saves that factor on ``part``), ``part`` (what
  the times cover), ``coupled_ms`` (the whole coupled step of that state, for scale), ``how``.
  Timed in 3 alternating rounds, best of each side (the machine's load only ever adds time).

  - ``no_dlvo``: DEM per LBM step on the φ̄ = 0.2 state with the DLVO kernels skipped
    (Ad_w = Ad_p = 0: Hamaker 0) vs evaluated (the Hamaker constants of Ad_w = Ad_p = 20; same
    n_sub, so only the kernel cost differs).
  - ``minimal_n_sub``: DEM per LBM step at the n_sub the stability bounds chose vs a fixed
    n_sub = 10 (``coupled_without_ms``: the coupled step with that DEM time swapped in).
  - ``early_stop_on_clog``: wall time of a clogging reduced trial (w/d 1.05 < 1 + a/d, d/δx 6,
    h/d 4, l/d 8) that stops at the clog vs the same trial run on to its D̄ = 200 — projected
    (not run): nominal steps to D̄ × that trial's measured ms per step (``projected = true``;
    a clogged suspension never reaches D̄, so without the stop it would run to the step limit,
    ``without_to_step_limit_ms``).
  - ``no_wall_work``: the bare LBM step of the test cell (``wall_fraction`` of its nodes are wall)
    with the kernel skipping the wall solid nodes vs updating them like fluid, through the
    kernel's switch ``Fluid.skip_wall_nodes`` where the LBM has it (``kernel_switch = true``);
    without that switch, vs an all-fluid box of the same node count (every node collided).
  - ``psm_merge_gap``: the LBM phase of coupled steps on the φ̄ = 0.2 state with the default
    ``Fluid.psm_merge_gap`` (short fluid runs between PSM runs taken into the PSM update) vs gap 0
    (every fluid run its own loop), alternating rounds.
  - ``particle_work_2N`` / ``particle_work_2x_domain``: mapping + gather + DEM per LBM step at
    N particles (φ̄ 0.1) vs ≈ 2N (φ̄ 0.2) in the same cell, and vs ≈ N (φ̄ 0.05) in a cell twice
    as long (``n_with``, ``n_without``; work ∝ particles gives ratio ≈ n_without / n_with,
    ``expected_ratio``; work ∝ domain would give 2 in the second row).
  - ``dlvo_pairs_within_cutoff``: the contact search of one DLVO sub-step on the φ̄ = 0.36 state.
    The DEM builds one cell-list pair list per sub-step with range R_i + R_j + 100 nm (the DLVO
    cutoff) and evaluates Hertz or DLVO on it: the list holds only pairs within the cutoff (no
    skin). ``with_ms``: that one search; ``without_ms``: a contact list (range R_i + R_j) plus a
    separate DLVO list (range + cutoff), i.e. two searches. ``pairs_contact``/``pairs_cutoff``:
    list lengths. The separate list is not implemented: it does not pay (ratio > 1 here means
    the single list is the cheaper one).
* ``kind="projection"``: the reference trial (w/d 1.8, St 0.1, h/d 15, l/d 20, d/δx 10, D̄ 200):
  LBM steps = D̄ d / (⟨v⟩ δt) at the nominal ⟨v⟩ (2.10), times the measured coupled step cost at
  φ̄ = 0.2 and 0.36 → hours (``quick``: scaled by the node count ratio); the suspension's ⟨v⟩ is
  below nominal once the channel fills (figure 8), which lengthens a real trial by the same factor
  (reported as ``v_ratio``, the measured mean v_z of moving particles / nominal ⟨v⟩ at the end of
  the timed steps).

Rates depend on the machine and its load (this one is shared); the numbers are for the report.
"""
from __future__ import annotations

import math
import time

import numba
import numpy as np

from solver.trial.injection import InjectionRegion, inject
from solver.dem import DEM, DEMParams, make_state
from solver.dem.cells import find_pairs
from solver.lbm.fluid import PSM_MERGE_GAP, Fluid
from solver.trial.run import Scene, Trial, run_trial

ROUNDS = 3                       # alternating rounds of each with/without pair (best of)
MIN_S = 0.05                     # each timed call of a small kernel repeats for at least this
N_SUB_FIXED = 10
CLOG_SCENE = dict(w_d=1.05, phi=0.3, St=0.3, resolution=6, h_d=4.0, l_d=8.0, ridge_count=1,
                  stop_D=200.0)


def _fill(trial: Trial, phi: float) -> int:
    """Fill the whole channel (z ∈ [0, l − d)) at φ̄ with the trial's random insertion;
    particles start at the local fluid velocity."""
    r = trial.region
    whole = InjectionRegion(r.x_lo, r.x_hi, r.h, 0.5 * trial.d, r.z_hi * 5.0 - 1.0 * trial.d,
                            r.obstacles)
    res = inject(np.zeros((0, 3)), trial.R, whole, phi, trial.rng, max_attempts=400000)
    v = trial.system.local_fluid_velocity_si(res.positions, trial.R)
    trial.system.add_particles(make_state(res.positions, trial.R, trial.scene.material().density,
                                          velocity=v))
    return res.n_inserted


def _dem_ms(state, params, geometry, f_ext, dt, n_sub, reps, min_s=0.0):
    """ms per DEM step (one LBM step of n_sub sub-steps) from a copy of ``state``: ``reps``
    steps, continued until ``min_s`` seconds have passed."""
    dem = DEM(state.copy(), params, geometry)
    dem.step(f_ext, dt, n_sub)               # compile / forces
    k = 0
    t0 = time.perf_counter()
    while k < reps or time.perf_counter() - t0 < min_s:
        dem.step(f_ext, dt, n_sub)
        k += 1
    return 1e3 * (time.perf_counter() - t0) / k


def _per_call_ms(fn, min_s=MIN_S):
    fn()
    k = 0
    t0 = time.perf_counter()
    while k < 3 or time.perf_counter() - t0 < min_s:
        fn()
        k += 1
    return 1e3 * (time.perf_counter() - t0) / k


def _alternate(fa, fb, rounds=ROUNDS):
    """Best (smallest) of fa() and of fb() (each returns ms) over alternating rounds: the load
    of the shared machine only ever adds time."""
    a, b = [], []
    for _ in range(rounds):
        a.append(fa())
        b.append(fb())
    return min(a), min(b)


def _timed_steps(sysm, warm, steps):
    """(ms per coupled step, {phase: ms per step}) over ``steps`` after ``warm`` steps."""
    sysm.step(warm)
    sysm.timing = True
    sysm.timers = {k: 0.0 for k in sysm.timers}
    t0 = time.perf_counter()
    sysm.step(steps)
    wall = 1e3 * (time.perf_counter() - t0) / steps
    sysm.timing = False
    return wall, {k: 1e3 * v / steps for k, v in sysm.timers.items()}


def _switch(name, with_ms, without_ms, part, coupled_ms, how, **extra) -> dict:
    return {"kind": "switch", "name": name, "with_ms": float(with_ms),
            "without_ms": float(without_ms),
            "ratio": float(without_ms) / float(with_ms) if with_ms > 0 else math.nan,
            "part": part, "coupled_ms": float(coupled_ms), "how": how, **extra}


# ---------------------------------------------------------------------------------------------
# the switches
# ---------------------------------------------------------------------------------------------
def _switch_no_dlvo(sysm, base, reps, coupled_ms):
    ref = Scene(w_d=1.8, St=0.1, phi=0.2, Ad_w=20.0, Ad_p=20.0, **base).derived
    p0 = sysm.dem.params
    p1 = DEMParams(p0.material, ref["A132"], ref["A131"], p0.dlvo)
    s, g, f, dt, n = sysm.state, sysm.dem.geometry, sysm.hydro_force_si.copy(), sysm.units.dt_si, sysm.n_sub
    off, on = _alternate(lambda: _dem_ms(s, p0, g, f, dt, n, reps, MIN_S),
                         lambda: _dem_ms(s, p1, g, f, dt, n, reps, MIN_S))
    return _switch("no_dlvo", off, on, "DEM per LBM step", coupled_ms,
                   f"Hamaker 0 (kernels skipped) vs A132 = {ref['A132']:.3g} J, A131 = "
                   f"{ref['A131']:.3g} J (Ad_w = Ad_p = 20), n_sub = {n} both",
                   n_particles=int(s.alive.sum()), n_sub=n)


def _switch_n_sub(sysm, reps, coupled_ms, dem_ms_in_step):
    s, g, f, dt = sysm.state, sysm.dem.geometry, sysm.hydro_force_si.copy(), sysm.units.dt_si
    p = sysm.dem.params
    n0 = sysm.n_sub
    a, b = _alternate(lambda: _dem_ms(s, p, g, f, dt, n0, reps, MIN_S),
                      lambda: _dem_ms(s, p, g, f, dt, N_SUB_FIXED, reps, MIN_S))
    return _switch("minimal_n_sub", a, b, "DEM per LBM step", coupled_ms,
                   f"n_sub = {n0} (chosen by the bounds) vs fixed {N_SUB_FIXED}",
                   n_sub=n0, n_sub_fixed=N_SUB_FIXED,
                   coupled_without_ms=coupled_ms - dem_ms_in_step + (b - a))


def _switch_early_stop(quick):
    kw = dict(CLOG_SCENE, clog_window_d=3.0) if quick else dict(CLOG_SCENE)
    sc = Scene(**kw)
    r = run_trial(sc, 1)
    tr = Trial(sc, 1)
    step_ms = 1e3 * r.wall_time / max(r.steps, 1)
    with_ms = 1e3 * r.wall_time
    return _switch("early_stop_on_clog", with_ms, tr.nominal_steps * step_ms, "trial wall time",
                   step_ms, "stops at the clog vs runs on to D̄ = 200 (projected: nominal steps × "
                   "measured ms per step of this trial)", projected=True, clogged=bool(r.clogged),
                   D_clog=float(r.D_clog), steps_with=int(r.steps), steps_without=int(tr.nominal_steps),
                   without_to_step_limit_ms=tr.max_steps * step_ms,
                   scene="w/d 1.05, phi 0.3, St 0.3, d/dx 6, h/d 4, l/d 8, 1 ridge, clog window "
                         f"{kw.get('clog_window_d', 20.0):g} d/<v>")


def _switch_walls(fluid, warm, steps, fluid_nodes):
    shape = fluid.shape
    bf = tuple(float(v) for v in fluid.body_force)

    def make(solid):
        return Fluid(shape, fluid.tau, collision=fluid.collision, body_force=bf, solid=solid,
                     dtype=fluid.dtype, psm=True)
    fa = make(fluid.solid)
    switch = hasattr(fa, "skip_wall_nodes")
    if switch:          # the kernel's own switch: the same test cell, wall nodes updated or not
        fb = make(fluid.solid)
        fb.skip_wall_nodes = False
        how = ("kernel skips the wall solid nodes vs updates them like fluid "
               "(Fluid.skip_wall_nodes), same test cell")
    else:               # no switch: an all-fluid box of the same node count stands for it
        fb = make(None)
        how = ("test cell (wall nodes on the kernel's solid-line path; the kernel has no switch "
               "to process them) vs an all-fluid box of the same node count")
    fa.step(warm)
    fb.step(warm)
    k = max(2, steps // ROUNDS)

    def run(fl):
        t0 = time.perf_counter()
        fl.step(k)
        return 1e3 * (time.perf_counter() - t0) / k
    a, b = _alternate(lambda: run(fa), lambda: run(fb))
    n = int(np.prod(shape))
    return _switch("no_wall_work", a, b, "LBM step, no particles", a, how,
                   wall_fraction=1.0 - fluid_nodes / n, nodes=n, kernel_switch=switch)


def _switch_merge_gap(sysm, steps, coupled_ms):
    """The LBM phase with the default PSM merge gap against gap 0, alternating rounds of coupled
    steps on the same (evolving) suspension."""
    fl = sysm.fluid
    k = max(2, steps // ROUNDS)

    def lbm_ms(gap):
        def run():
            fl.psm_merge_gap = gap
            return _timed_steps(sysm, 0, k)[1]["lbm"]
        return run
    a, b = _alternate(lbm_ms(PSM_MERGE_GAP), lbm_ms(0))
    fl.psm_merge_gap = PSM_MERGE_GAP
    return _switch("psm_merge_gap", a, b, "LBM phase of the coupled step", coupled_ms,
                   f"fluid runs of <= {PSM_MERGE_GAP} nodes between PSM runs through the PSM update "
                   f"(Fluid.psm_merge_gap, the default) vs 0, best of alternating rounds of {k} "
                   "coupled steps on the phi 0.2 state", gap=PSM_MERGE_GAP)


def _switch_particle_work(base, warm, steps):
    L = base["l_d"]
    cases = ((L, 0.1), (L, 0.2), (2 * L, 0.05))
    systems, ns = [], []
    for l_d, phi in cases:
        tr = Trial(Scene(w_d=1.8, St=0.1, phi=phi, stop_D=200.0, **dict(base, l_d=l_d)), 12345)
        ns.append(_fill(tr, phi))
        tr.system.step(warm)
        systems.append(tr.system)
    best = [math.inf] * 3
    wall0 = math.inf
    for _ in range(ROUNDS):               # the three cases in turn, best of the rounds
        for i, sysm in enumerate(systems):
            wall, tm = _timed_steps(sysm, 0, steps)
            best[i] = min(best[i], tm["map"] + tm["gather"] + tm["dem"])
            if i == 0:
                wall0 = min(wall0, wall)
    (a, b, c), (na, nb, nc) = best, ns
    how = ("mapping + gather + DEM per LBM step of coupled steps (best of 3 alternating rounds), "
           "cell filled by random insertion")
    return [
        _switch("particle_work_2N", a, b, "mapping + gather + DEM per LBM step", wall0,
                how + f": phi 0.1 vs 0.2 in l/d {L:g}", n_with=na, n_without=nb,
                expected_ratio=nb / na if na else math.nan),
        _switch("particle_work_2x_domain", a, c, "mapping + gather + DEM per LBM step", wall0,
                how + f": phi 0.1 in l/d {L:g} vs phi 0.05 in l/d {2 * L:g}", n_with=na,
                n_without=nc, expected_ratio=nc / na if na else math.nan),
    ]


def _switch_dlvo_list(sysm, coupled_ms):
    s, g = sysm.state, sysm.dem.geometry
    cut = sysm.dem.params.dlvo.cutoff
    pos, rad, alive = s.position, s.radius, s.alive

    def search(extra):
        return lambda: find_pairs(pos, rad, alive, g.x_hi, g.h, 0.0, g.l, extra)
    one, two = _alternate(lambda: _per_call_ms(search(cut)),
                          lambda: _per_call_ms(search(0.0)) + _per_call_ms(search(cut)))
    n_c = search(0.0)()[0].size
    n_d = search(cut)()[0].size
    return _switch("dlvo_pairs_within_cutoff", one, two, "pair search per DEM sub-step", coupled_ms,
                   f"one list at R_i + R_j + {cut:g} m (implemented) vs a contact list plus a "
                   "separate DLVO list (two searches; not implemented: it does not pay)",
                   pairs_contact=int(n_c), pairs_cutoff=int(n_d), n_particles=int(alive.sum()))


# ---------------------------------------------------------------------------------------------
def run_benchmark(quick: bool = False) -> list[dict]:
    if quick:
        base = dict(resolution=6, h_d=6.0, l_d=8.0, ridge_count=2)
        warm, steps = 20, 60
    else:
        base = dict(resolution=10, h_d=15.0, l_d=20.0, ridge_count=5)
        warm, steps = 20, 150
    rows = []
    coupled = {}
    trials = {}
    dem_in_step = {}
    threads = numba.get_num_threads()
    for phi in (0.05, 0.2, 0.36):
        sc = Scene(w_d=1.8, St=0.1, phi=phi, stop_D=200.0, **base)
        tr = Trial(sc, 12345)
        n = _fill(tr, phi)
        sysm = tr.system
        wall, tm = _timed_steps(sysm, warm, steps)
        s = sysm.state
        live = s.alive > 0
        # DLVO cost: the same state and n_sub with the DLVO kernels on
        p0 = sysm.dem.params
        p1 = DEMParams(p0.material, 2e-21, 2e-21, p0.dlvo)
        f = sysm.hydro_force_si.copy()
        reps = max(5, steps // 5)
        dem_off = _dem_ms(s, p0, sysm.dem.geometry, f, sysm.units.dt_si, sysm.n_sub, reps)
        dem_on = _dem_ms(s, p1, sysm.dem.geometry, f, sysm.units.dt_si, sysm.n_sub, reps)
        moving = np.einsum("ij,ij->i", s.velocity[live], s.velocity[live]) > (0.01 * tr.v_ref) ** 2
        v_ratio = float(s.velocity[live][moving, 2].mean() / tr.v_ref) if moving.any() else math.nan
        row = {"kind": "breakdown", "phi": phi, "n_particles": int(live.sum()), "n_inserted": n,
               "n_sub": sysm.n_sub, "shape": list(sysm.fluid.shape), "threads": threads,
               "steps": steps, "coupled_ms": wall, "lbm": tm["lbm"],
               "mapping": tm["map"] + tm["gather"], "dem": tm["dem"],
               "dlvo": max(0.0, dem_on - dem_off), "dem_with_dlvo_ms": dem_on,
               "dem_only_ms": dem_off, "v_ratio": v_ratio,
               "quick": quick}
        rows.append(row)
        coupled[phi] = wall
        dem_in_step[phi] = tm["dem"]
        if phi != 0.05:
            trials[phi] = tr          # the φ̄ = 0.2 and 0.36 states serve the switches below
        fluid_nodes = tr.cell.fluid_nodes
        shape = sysm.fluid.shape
    # bare LBM on the same lattice (the last trial's fluid, particles removed: B = 0)
    last = trials[0.36].system
    fl = last.fluid
    last._clear_map()
    fl.mark_psm_lines(np.zeros(0, dtype=np.int64))
    fl.step(warm)
    t0 = time.perf_counter()
    for _ in range(steps):
        fl.step(1)
    bare = 1e3 * (time.perf_counter() - t0) / steps
    fl.mark_psm_lines(np.zeros(0, dtype=np.int64))
    rows.append({"kind": "bare_lbm", "shape": list(shape), "threads": threads,
                 "ms_per_step": bare, "mlups": fluid_nodes / (bare * 1e-3) / 1e6,
                 "ratio_coupled_over_bare_phi0.2": bare / coupled[0.2], "quick": quick})
    # the "model only what a scene needs" switches
    reps = max(5, steps // 5)
    s02 = trials[0.2].system
    sw = [_switch_no_dlvo(s02, base, reps, coupled[0.2]),
          _switch_n_sub(s02, reps, coupled[0.2], dem_in_step[0.2]),
          _switch_early_stop(quick),
          _switch_walls(fl, warm, steps, fluid_nodes),
          _switch_merge_gap(s02, steps, coupled[0.2]),
          *_switch_particle_work(base, 5, max(10, steps // 6)),
          _switch_dlvo_list(trials[0.36].system, coupled[0.36])]
    for r in sw:
        r.update(threads=threads, quick=quick)
    rows.extend(sw)
    ref = Scene(w_d=1.8, St=0.1, phi=0.2, stop_D=200.0, resolution=10, h_d=15.0, l_d=20.0)
    ref_steps = ref.derived["lbm_steps_estimate"]
    scale = 1.0 if not quick else float(np.prod(ref.cell().shape)) / float(np.prod(shape))
    rows.append({"kind": "projection", "trial": "w/d 1.8, St 0.1, h/d 15, l/d 20, d/dx 10, D 200",
                 "lbm_steps_nominal": ref_steps,
                 "hours_at_phi0.2": ref_steps * coupled[0.2] * scale / 3.6e6,
                 "hours_at_phi0.36": ref_steps * coupled[0.36] * scale / 3.6e6,
                 "hours_bare_lbm": ref_steps * bare * scale / 3.6e6,
                 "scaled_from_quick_domain": quick, "threads": threads,
                 "note": "nominal <v>; a filled channel moves slower (v_ratio in the breakdown rows), "
                         "which lengthens the trial by 1/v_ratio"})
    return rows


if __name__ == "__main__":  # pragma: no cover
    import json
    import sys
    for r in run_benchmark(quick="--quick" in sys.argv):
        print(json.dumps(r))
