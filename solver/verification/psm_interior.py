"""Fluid mass inside a fixed PSM sphere (nodes it covers fully, B = 1) while the fluid flows past.

The problem is the simple cubic array of :mod:`solver.verification.sphere_array` (one sphere in a
periodic L³ box, c 0.125, d/δx 10, BGK τ 1, Guo forcing, B2 weighting, linear ε), started from
rest and driven by a body force G ẑ. Lattice units. Measured: Noble & Torczynski's
non-equilibrium bounce-back (NEBB) solid operator, the paper's, moves fluid mass from the free
fluid into the sphere's interior at a steady rate, without bound; the superposition and SC3
operators keep the interior density steady. The excess is a neutral mode the flow does not see:
raised by hand to 1.8, the interior density gives off part of it within ~20 steps, settles near
1.36 and stays there, and the flow through the array is unchanged to 1e-6
(:func:`interior_excess_response`); so the trials' density check leaves those nodes out of its
bound (solver.trial.health.density_failure). lbmpy's NEBB (``PSMConfig(solid_collision=1)``, an
implementation written elsewhere) moves mass into the interior too, at a lower rate; the two codes
differ only in how the body force enters the partly covered nodes (lbmpy scales the Guo terms by
1 − B; :mod:`solver.verification.lbmpy_psm`). Total
mass stays conserved to round-off in every case: the interior gains what the free fluid loses.

Why it matters: in a trial, particles that stand for a long time in a flow (a deposit) gain
interior density the same way, fastest next to walls and ridges; the trials' health series
(docs/dataset.md ``hs_rho_dev_max``) and the density check's diagnosis (which says when its node
is inside a particle) show it. docs/design.md §8 item 13 has the numbers from the trials.

:func:`interior_mass_rate` measures one operator; :func:`psm_interior_cases` gives the records:
NEBB reported (the method's, with lbmpy's rate beside it when lbmpy is installed), the NEBB
interior excess checked passive, superposition and SC3 checked bounded.
"""
from __future__ import annotations

import numpy as np

from solver.lbm.fluid import Fluid
from solver.lbm.psm import sphere_fields
from solver.verification.registry import Record, register
from solver.verification.sphere_array import sphere_array_box

#: body force of the measurement (lattice units): a free-stream speed ⟨u_z⟩ ≈ 2.5e-3 at c 0.125
G_INTERIOR = 3e-5
#: bounded: |Δ⟨ρ⟩_interior| over the second half of the run, absolute (NEBB's is ~1e-4 there)
BOUNDED_TOL = 1e-6
#: the interior density a paper-tier trial failed at (docs/design.md §8 item 13)
EXCESS_SCALE = 1.8
#: passive: |relative change of the mass flux| after an interior excess has relaxed; 1 % of the
#: 1 % bar a change of the nominal drag is held to (issue 12's regression test); measured 9e-7
PASSIVE_TOL = 1e-4


def _sphere(c: float, resolution: float, tau: float):
    L, a = sphere_array_box(c, resolution)
    eps, B, us = sphere_fields((L, L, L), [(L / 2, L / 2, L / 2)], a, tau)
    return L, a, eps, B, us


def _rate(fluid, inside, outside, steps: int, samples: int = 16) -> dict:
    """Step ``fluid`` (``step(n)``, ``fields()``) for ``steps``, sampling the mean density of the
    ``inside`` and ``outside`` nodes ``samples`` times (the series, for the figure); the slopes
    per step over the second half (least squares; the interior's also over each half of that
    window, to tell a steady drift from one that settles or runs away), the change of the
    interior mean over the second half, and the end values."""
    t, rin, rout = [], [], []
    for k in range(samples + 1):
        if k:
            fluid.step(steps // samples)
        rho, _ = fluid.fields()
        t.append(float(fluid.time))
        rin.append(float(rho[inside].mean()))
        rout.append(float(rho[outside].mean()))
    h, q = samples // 2, samples // 4
    T, I, O = np.asarray(t), np.asarray(rin), np.asarray(rout)
    return {"slope_interior": float(np.polyfit(T[h:], I[h:], 1)[0]),
            "slope_interior_first": float(np.polyfit(T[h:h + q + 1], I[h:h + q + 1], 1)[0]),
            "slope_interior_second": float(np.polyfit(T[h + q:], I[h + q:], 1)[0]),
            "slope_free": float(np.polyfit(T[h:], O[h:], 1)[0]),
            "delta_interior": rin[-1] - rin[h], "rho_interior_end": rin[-1],
            "rho_free_end": rout[-1], "steps": int(fluid.time),
            "series_step": t, "series_rho_interior": rin, "series_rho_free": rout}


def interior_mass_rate(solid_operator: str = "nebb", c: float = 0.125, resolution: float = 10,
                       tau: float = 1.0, G: float = G_INTERIOR, steps: int = 20_000) -> dict:
    """This code's interior mass rate for one solid operator (module docstring): {"slope_interior"
    (d⟨ρ⟩/dt per step over the sphere's B = 1 nodes), "slope_free" (the same over B = 0 nodes),
    "delta_interior", "rho_interior_end", "rho_free_end", "steps", "n_interior", "L", "a"}."""
    L, a, eps, B, us = _sphere(c, resolution, tau)
    fl = Fluid((L, L, L), tau, collision="bgk", body_force=(0.0, 0.0, G), psm=True,
               solid_operator=solid_operator)
    fl.set_psm(eps=eps, us=us)
    inside = B >= 1.0 - 1e-12
    out = _rate(fl, inside, B == 0, steps)
    out.update(n_interior=int(inside.sum()), L=L, a=a)
    return out


def lbmpy_interior_mass_rate(c: float = 0.125, resolution: float = 10, tau: float = 1.0,
                             G: float = G_INTERIOR, steps: int = 20_000) -> dict | None:
    """lbmpy's NEBB PSM on the same box and ε (:class:`solver.verification.lbmpy_psm._LbmpyBox`);
    the keys of :func:`interior_mass_rate`, or None without lbmpy."""
    from solver.verification.lbmpy_psm import _LbmpyBox, lbmpy_available
    if lbmpy_available() is not None:
        return None
    L, a, eps, B, us = _sphere(c, resolution, tau)
    box = _LbmpyBox(L, tau, G, B, us)
    inside = B >= 1.0 - 1e-12
    out = _rate(box, inside, B == 0, steps)
    out.update(n_interior=int(inside.sum()), L=L, a=a)
    return out


def interior_excess_response(scale: float = EXCESS_SCALE, settle: int = 4000, after: int = 4000,
                             c: float = 0.125, resolution: float = 10, tau: float = 1.0,
                             G: float = G_INTERIOR) -> dict:
    """What an interior density excursion does to the flow (NEBB; docs/design.md §8 item 13).

    Two copies of the fixed sphere of :func:`interior_mass_rate` run ``settle`` steps to the
    steady flow; then the populations of the sphere's B = 1 nodes in one copy are multiplied by
    ``scale`` (density × scale, same velocity) and both run ``after`` steps more. Measured: the
    mass flux ⟨ρ u_z⟩ over the nodes outside the interior, whose ratio to the driving force is
    the array's drag coefficient (the force on the sphere itself is fixed by the box's momentum
    balance, so it says nothing here); its relative change at the end and its largest over the
    first 100 steps after the kick (the transient); the interior's mean density just after the
    kick and at the end, and the change over the last half (a neutral mode stays where it
    settles, neither relaxing to 1 nor growing); the free fluid's mean density at the end (the
    box is small: the mass the interior gives off raises it). Lattice units."""
    L, a, eps, B, us = _sphere(c, resolution, tau)
    inside, free = B >= 1.0 - 1e-12, B == 0

    def box():
        fl = Fluid((L, L, L), tau, collision="bgk", body_force=(0.0, 0.0, G), psm=True,
                   solid_operator="nebb")
        fl.set_psm(eps=eps, us=us)
        fl.step(settle + settle % 2)       # even: the natural layout, the populations in place
        return fl

    def flux(fl):
        rho, u = fl.fields()
        return float((rho * u[2])[~inside].mean()), float(rho[inside].mean()), float(rho[free].mean())

    ref, kick = box(), box()
    for f in kick.f:
        f[inside] *= scale
    rho_kicked = flux(kick)[1]
    transient = 0.0
    for _ in range(50):                    # the first 100 steps after the kick
        ref.step(2), kick.step(2)
        transient = max(transient, abs(flux(kick)[0] / flux(ref)[0] - 1))
    for fl in (ref, kick):
        fl.step(after // 2 - 100)
    half = flux(kick)[1]
    for fl in (ref, kick):
        fl.step(after - after // 2)
    (j0, _, _), (j1, rin, rfree) = flux(ref), flux(kick)
    return {"flux_rel_change": float(j1 / j0 - 1), "flux_transient_max": transient,
            "rho_interior_kicked": rho_kicked, "rho_interior_end": rin,
            "rho_interior_drift_last_half": rin - half, "rho_free_end": rfree,
            "scale": scale, "settle": settle, "after": after, "L": L, "a": a,
            "n_interior": int(inside.sum())}


def interior_excess_moving(scale: float = EXCESS_SCALE, U: float = 1e-3, steps: int = 8000,
                           c: float = 0.125, resolution: float = 10, tau: float = 1.0,
                           G: float = G_INTERIOR) -> dict:
    """What an interior density excess does when the particle moves (NEBB; docs/design.md §8
    item 13): the Galilean test. The sphere of :func:`interior_mass_rate` with solid velocity
    u_s = ±U ẑ, the fluid started at the same velocity and driven by G ẑ, so that without any
    excess the flow relative to the sphere is the same in both (the method is Galilean invariant
    to round-off there: measured 4e-4 relative). With the interior populations multiplied by
    ``scale`` at the start (a 1.8 kick settles near 1.36, the free fluid near 1.04), the
    mass-weighted mean velocity of the fluid outside the interior relative to the sphere, after
    ``steps``, differs between +U and −U: the excess drags the fluid along with the particle.
    Returned: the relative velocities {"u_rel": {(scale, sign): value}}, the Galilean asymmetry
    (u_rel(+U) − u_rel(−U)) / (u_rel(+U) + u_rel(−U)) without and with the excess, and the slip
    coefficient k = (u_rel(+U) − u_rel(−U)) / (2 U (ρ_int − ρ_free)): the error of the relative
    velocity per unit of the particle's velocity (in the lattice frame) and per unit of interior
    excess over the surrounding fluid. Lattice units."""
    L, a, eps, B, us = _sphere(c, resolution, tau)
    inside = B >= 1.0 - 1e-12
    out = {"u_rel": {}, "rho_excess": {}}
    for k in (1.0, scale):
        for sign in (1, -1):
            fl = Fluid((L, L, L), tau, collision="bgk", body_force=(0.0, 0.0, G), psm=True,
                       solid_operator="nebb")
            usv = np.zeros((3, L, L, L))
            usv[2][B > 0] = sign * U
            fl.set_psm(eps=eps, us=usv)
            fl.initialise(u0=np.array([0.0, 0.0, sign * U]))
            for f in fl.f:
                f[inside] *= k
            fl.step(steps + steps % 2)
            rho, u = fl.fields()
            m = float(rho[~inside].sum())
            out["u_rel"][f"{k:g},{sign:+d}"] = float((rho * u[2])[~inside].sum()) / m - sign * U
            out["rho_excess"][f"{k:g},{sign:+d}"] = float(rho[inside].mean() - rho[B == 0].mean())
    ur = out["u_rel"]

    def asym(k):
        p, q = ur[f"{k:g},+1"], ur[f"{k:g},-1"]
        return (p - q) / (p + q)

    exc = 0.5 * (out["rho_excess"][f"{scale:g},+1"] + out["rho_excess"][f"{scale:g},-1"])
    out.update(asymmetry_plain=asym(1.0), asymmetry_excess=asym(scale), excess=exc,
               slip_coefficient=(ur[f"{scale:g},+1"] - ur[f"{scale:g},-1"]) / (2 * U * exc),
               U=U, scale=scale, steps=steps, L=L, a=a)
    return out


@register("lbm", quick=False)
def psm_interior_cases(steps: int = 20_000, G: float = G_INTERIOR) -> list[Record]:
    """NEBB: reported, value = interior density rate per step, reference = lbmpy's NEBB rate
    (NaN without lbmpy); NEBB passive: value = |relative change of the mass flux| after an
    interior excess ×:data:`EXCESS_SCALE` relaxed, reference 0, tolerance :data:`PASSIVE_TOL`.
    Superposition and SC3: value = |Δ⟨ρ⟩_interior| over the second half,
    reference 0, tolerance :data:`BOUNDED_TOL` absolute."""
    ours = interior_mass_rate("nebb", G=G, steps=steps)
    theirs = lbmpy_interior_mass_rate(G=G, steps=steps)
    ref = theirs["slope_interior"] if theirs else float("nan")
    ratio = ours["slope_interior"] / ref if theirs else float("nan")
    recs = [Record(
        "psm_interior_mass_nebb", "lbm", ours["slope_interior"], ref, float("nan"),
        "d<rho>_interior/dt per step (lattice units)", True,
        {**ours, "lbmpy": theirs, "ratio_to_lbmpy": ratio, "G": G}, report_only=True,
        note=(f"NEBB moves mass into the fixed sphere's interior at {ours['slope_interior']:+.3g} "
              f"per step (free fluid {ours['slope_free']:+.3g})"
              + (f"; lbmpy's NEBB {ref:+.3g} ({ratio:.2f}x)" if theirs else "; lbmpy not installed")
              + ": the method's, unbounded"))]
    r = interior_excess_response(G=G)
    v = abs(r["flux_rel_change"])
    recs.append(Record(
        "psm_interior_excess_passive_nebb", "lbm", v, 0.0, PASSIVE_TOL,
        "|relative change of the mass flux| after an interior excess relaxed", bool(v <= PASSIVE_TOL),
        {**r, "G": G},
        note=(f"interior density x{r['scale']:g} (to {r['rho_interior_kicked']:.2f}) settles at "
              f"{r['rho_interior_end']:.3f} and then moves only at the method's drift "
              f"({r['rho_interior_drift_last_half']:+.1e} over the last {r['after'] // 2} steps"
              f"); the flow through the array changes by {r['flux_rel_change']:+.1e} "
              f"(transient up to {r['flux_transient_max']:.1e}): the flow does not see it")))
    r = interior_excess_moving(G=G)
    recs.append(Record(
        "psm_interior_excess_moving_nebb", "lbm", r["slip_coefficient"], float("nan"),
        float("nan"), "slip of the relative velocity per (particle velocity x interior excess)",
        True, {**r, "G": G}, report_only=True,
        note=(f"a moving particle with an interior excess drags the fluid along: at an excess "
              f"{r['excess']:.2f} over the surrounding fluid the relative velocity differs by "
              f"{100 * r['asymmetry_excess']:+.1f} % between +U and -U (without it "
              f"{100 * r['asymmetry_plain']:+.2f} %): slip coefficient "
              f"{r['slip_coefficient']:.2f}, the method's")))
    for op in ("superposition", "sc3"):
        r = interior_mass_rate(op, G=G, steps=steps)
        v = abs(r["delta_interior"])
        recs.append(Record(f"psm_interior_mass_{op}", "lbm", v, 0.0, BOUNDED_TOL,
                           "|change of <rho>_interior| over the second half (abs. tol)",
                           bool(v <= BOUNDED_TOL), {**r, "G": G}))
    return recs
