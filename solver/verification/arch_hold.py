"""Does an arch hold? Stand-alone DEM arches at the upstream face of a ridge pair.

The reference case (w/d 1.8, St 0.1, φ̄ 0.07) clogs in the paper and in this solver's standard
tier (realised w/d 1.75, a/d 0.125) but not in its screening tier (realised w/d 1.833, a/d 0.167).
This module asks the contact-mechanics half of that question without the fluid: given the
realised geometry of a tier, the Coulomb friction μ (with the tangential history of the contact
model) and a streamwise load per particle, does a two-particle arch stay put?

Geometry (SI, the DEM frame of :class:`solver.dem.Geometry`): recessed planes at x = 0 and
x = W_r = w + a; one pair of facing ridges of height a over z ∈ [0, L_r], spanning y. An arch
particle A rests on the lower recessed plane against the lower ridge's upstream corner; B rests on
the upper recessed plane, upstream of A and touching it. (B cannot rest against the upper ridge
corner as well: both corners are at the same z, and two spheres there would be 1.9 d − d = 0.9 d
apart at the paper's geometry.) The inclination of the A–B line is fixed by W_r:
Δx = W_r − d, Δz = √(d² − Δx²) — 0.436 d at the paper's W_r = 1.9 d, 0.484 d at the standard
tier's 1.875 d, and 0 at the screening tier's 2.0 d, where A and B sit side by side, each against
its own ridge corner.

Configurations:

- ``line``: a line of such pairs along y, touching their neighbours (spacing d, periodic y) —
  the planar-channel arch that propagates across the span before a clog;
- ``single``: one pair in a wide y box, with B displaced in y by ``offset`` (in d) from A's plane
  — a local arch.

Loads: each particle carries a constant streamwise force ``load`` × F_St (F_St = 3π ρ_f ν d ⟨v⟩,
the Stokes drag at the channel mean velocity) plus a linear drag −c v (c = ``drag_factor`` ×
3π ρ_f ν d) that stands in for the fluid's damping, so a failed arch moves off at about
``load/drag_factor`` ⟨v⟩ and a held one comes to rest. The arch *held* when no particle moved
more than ``hold_d`` d downstream over ``time_d`` d/⟨v⟩ of loading.

How it fails (kinematics, so free of the contact model's damping): every :data:`WATCH_EVERY` steps,
while A and B touch and move against each other faster than :data:`FAILING_SPEED` ⟨v⟩ (the arch
failing, not settling), the run reads the slip at the A–B contact — the tangential velocity of
B's surface point relative to A's, including ω × R — over their relative speed: 0 for spheres
that roll round each other, 1 for a sliding contact of non-rotating spheres. An arch that fails
with a small slip ratio failed by rolling, which no friction coefficient resists (there is no
rolling resistance, as in the paper, §2.2). A held arch has no failing phase (its slip ratio is
NaN).

Rigid-contact statics is homogeneous in the load, so whether an arch is statically admissible
depends on geometry and μ only; the load's size enters through the Hertz deformation and the
dynamics of settling. The fluid's load on a blocked arch is measured separately by
:func:`arch_load_in_fluid` (paper scene, coupled LBM–DEM, arch particles held fixed).

No I/O. Units SI unless a name ends in ``_d`` (particle diameters).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from solver.dem import DEM, DEMParams, Geometry, Material, make_state

#: DEM steps between readings of the contacts' utilisation and the A–B slip
WATCH_EVERY = 50
#: relative A–B speed (in ⟨v⟩) above which the pair counts as failing
FAILING_SPEED = 0.1


@dataclass(frozen=True)
class ArchCase:
    """One stand-alone DEM arch case (lengths in particle diameters)."""

    Wr_d: float                 # recessed width w + a
    a_d: float                  # ridge height
    mu: float = 1.0
    config: str = "line"        # "line" | "single"
    offset_d: float = 0.0       # y displacement of B ("single")
    load: float = 5.0           # streamwise load per particle, in F_St
    drag_factor: float = 5.0    # damping coefficient, in 3π ρ_f ν d
    time_d: float = 10.0        # loading time, in d/⟨v⟩
    hold_d: float = 0.5         # downstream displacement that counts as "not held"
    n_pairs: int = 3            # pairs in the line ("line")


def max_pair_offset_d(Wr_d: float) -> float:
    """Largest spanwise offset (in d) at which two spheres riding on opposite recessed planes
    W_r apart still touch: √(1 − (W_r/d − 1)²); 0 at W_r = 2 d (they meet only exactly
    side by side), NaN beyond. The capture cross-section of the two-particle arch."""
    dx = Wr_d - 1.0
    return math.sqrt(1.0 - dx * dx) if dx <= 1.0 + 1e-12 else math.nan


def arch_positions(case: ArchCase, d: float) -> tuple[np.ndarray, float] | None:
    """Initial centres (n, 3) of the arch particles and the y period (m); None when the
    configuration does not exist (B cannot touch A at that offset)."""
    R = 0.5 * d
    a = case.a_d * d
    Wr = case.Wr_d * d
    if not (R > a):
        raise ValueError("ridge height must be below the particle radius")
    # A: on the lower plane (x = R) against the ridge corner (x = a, z = 0)
    xA = R
    zA = -math.sqrt(R * R - (R - a) ** 2)
    xB = Wr - R
    dx = xB - xA
    if dx > d * (1.0 + 1e-9):
        raise ValueError(f"W_r = {case.Wr_d} d: the pair cannot span the channel")
    if case.config == "line":
        h = case.n_pairs * d
        dz = math.sqrt(max(d * d - dx * dx, 0.0))
        rows = []
        for j in range(case.n_pairs):
            y = (j + 0.5) * d
            rows += [(xA, y, zA), (xB, y, zA - dz)]
        return np.array(rows), h
    if case.config == "single":
        h = 8.0 * d
        oy = case.offset_d * d
        if dx * dx + oy * oy > d * d * (1.0 + 1e-9):
            return None
        dz = math.sqrt(max(d * d - dx * dx - oy * oy, 0.0))
        return np.array([(xA, 0.5 * h, zA), (xB, 0.5 * h + oy, zA - dz)]), h
    raise ValueError(f"config must be 'line' or 'single', got {case.config!r}")


def hold_test(case: ArchCase, *, d: float = 5e-6, v_mean: float = 0.054, rho_f: float = 1000.0,
              nu: float = 1e-6, density: float = 3500.0, dt: float = 2.0e-8) -> dict:
    """Load the arch of ``case`` and report whether it held (module docstring).

    Returns ``exists`` (False: the pair cannot touch at that offset — no such arch), ``held``,
    the largest downstream displacement (d), the largest final speed (⟨v⟩), the number of
    DEM steps, and how it failed (module docstring): the median A–B ``slip_ratio`` while the
    pair failed (NaN when it held or never moved apart)."""
    placed = arch_positions(case, d)
    if placed is None:
        return {"exists": False, "held": False, "displacement_d": math.nan,
                "final_speed": math.nan, "steps": 0, "slip_ratio": math.nan}
    pos, h = placed
    a, Wr, L = case.a_d * d, case.Wr_d * d, 1.0 * d
    boxes = np.array([[[0.0, 0.0, 0.0], [a, h, L]], [[Wr - a, 0.0, 0.0], [Wr, h, L]]])
    geom = Geometry(Wr, h, 50.0 * d, boxes)
    st = make_state(pos, 0.5 * d, density)
    dem = DEM(st, DEMParams(Material(friction=case.mu, density=density)), geom)
    slips = []
    f_st = 3.0 * math.pi * rho_f * nu * d * v_mean
    c = case.drag_factor * 3.0 * math.pi * rho_f * nu * d
    z0 = st.position[:, 2].copy()
    n_steps = int(math.ceil(case.time_d * d / v_mean / dt))
    for k in range(n_steps):
        f = -c * st.velocity
        f[:, 2] += case.load * f_st
        dem.step(f, dt, 1)
        if k % WATCH_EVERY:
            continue
        st = dem.state
        ratio = _slip_ratio(st.position, st.velocity, st.omega, 0.5 * d, h, FAILING_SPEED * v_mean)
        if math.isnan(ratio):
            continue
        slips.append(ratio)
    st = dem.state
    disp = float((st.position[:, 2] - z0).max() / d)
    speed = float(np.sqrt((st.velocity ** 2).sum(1)).max() / v_mean)
    held = disp < case.hold_d
    return {"exists": True, "held": held, "displacement_d": disp, "final_speed": speed,
            "steps": n_steps,
            "slip_ratio": float(np.median(slips)) if slips and not held else math.nan}


def _slip_ratio(pos, vel, omega, R: float, h: float, v_min: float) -> float:
    """|tangential velocity of B's contact point relative to A's| / |v_B − v_A| for particles
    0 (A) and 1 (B) while they touch and move apart faster than ``v_min``; NaN otherwise."""
    r = pos[1] - pos[0]
    r[1] -= h * round(r[1] / h)
    dist = float(np.sqrt(r @ r))
    rel = vel[1] - vel[0]
    speed = float(np.sqrt(rel @ rel))
    if dist > 2.0 * R * (1.0 + 1e-3) or speed < v_min:
        return math.nan
    n = r / dist
    v_c = rel + np.cross(omega[1], -R * n) - np.cross(omega[0], R * n)
    v_t = v_c - (v_c @ n) * n
    return float(np.sqrt(v_t @ v_t)) / speed


def tier_geometries() -> dict:
    """(W_r/d, a/d) of the reference case (w/d 1.8, a/d 0.1) as each tier's lattice realises it
    (w and a rounded to whole nodes, as :func:`solver.lbm.geometry.test_cell` does)."""
    from solver.fidelity import TIERS
    out = {}
    for tier, num in TIERS.items():
        N = num["resolution"]
        w, a = round(1.8 * N), round(0.1 * N)
        out[tier] = ((w + a) / N, a / N)
    return out


def study(mus=(1.0, 0.6, 0.2), offsets=(0.0, 0.1, 0.2, 0.4), loads=(1.0, 10.0), progress=None,
          **kw) -> list[dict]:
    """The hold test over the tiers' realised geometries × μ × configuration × load;
    ``progress(row)`` is called after each case."""
    rows = []
    for tier, (Wr, a) in tier_geometries().items():
        for mu in mus:
            for load in loads:
                cases = [ArchCase(Wr, a, mu, "line", load=load)]
                cases += [ArchCase(Wr, a, mu, "single", offset_d=o, load=load) for o in offsets]
                for c in cases:
                    r = hold_test(c, **kw)
                    rows.append({"tier": tier, "Wr_d": Wr, "a_d": a, "mu": mu, "config": c.config,
                                 "offset_d": c.offset_d, "load_F_St": load, **r})
                    if progress is not None:
                        progress(rows[-1])
    return rows


#: The registered cases: (config, offset d, μ, load F_St) at each tier's realised geometry.
CASES = (("line", 0.0, 1.0, 10.0), ("line", 0.0, 0.2, 10.0), ("single", 0.2, 1.0, 10.0))


def expected_outcome(case: ArchCase) -> str:
    """What rigid-sphere statics predicts (the reference of the registered records).

    In-plane (offset 0) the arch's contact normals all lie in the x–z plane and pass through the
    sphere centres, so normal forces alone balance a streamwise load whatever μ (the ridge corner
    and the A–B contact carry it): *holds*. With B displaced spanwise the A–B normal has a y
    component that nothing balances but friction, and a sphere with no rolling resistance rolls
    round its neighbour: *fails*. Where W_r = 2 d an offset pair cannot touch at all: *no arch*."""
    if case.config == "single" and case.offset_d > 0:
        m = max_pair_offset_d(case.Wr_d)
        return "no arch" if not (case.offset_d <= m + 1e-12) else "fails"
    return "holds"


def arch_records() -> list:
    """Registered records: each tier's realised geometry × :data:`CASES`; value = largest
    downstream displacement (d), passed when the outcome is the one :func:`expected_outcome`
    predicts."""
    from .registry import Record
    out = []
    for tier, (Wr, a) in tier_geometries().items():
        for config, offset, mu, load in CASES:
            c = ArchCase(Wr, a, mu, config, offset_d=offset, load=load)
            r = hold_test(c)
            outcome = "no arch" if not r["exists"] else ("holds" if r["held"] else "fails")
            want = expected_outcome(c)
            out.append(Record(
                f"dem_arch_{tier}_{config}_off{offset:g}_mu{mu:g}", "dem", r["displacement_d"],
                c.hold_d, 0.0, "d (downstream displacement; held below the reference)",
                outcome == want,
                {"tier": tier, "Wr_d": Wr, "a_d": a, "mu": mu, "config": config, "offset_d": offset,
                 "load_F_St": load, "outcome": outcome, "expected": want,
                 "capture_offset_d": max_pair_offset_d(Wr), "final_speed": r["final_speed"],
                 "slip_ratio": r["slip_ratio"]}))
    return out


def _register():
    from .registry import register
    register("dem", quick=False)(arch_records)


_register()
