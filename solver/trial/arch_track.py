"""Arches during a trial: how many span the channel, how long each lasts and what breaks it
(Di Vaira et al. 2023, §3.3 and figure 9(a): local arches form before a clog and need not lead
to one; figure 8: the dips of ⟨v⟩ they cause).

Every :data:`ARCH_EVERY_D` · d/⟨v⟩ (⟨v⟩ the scene's nominal mean velocity; counted in steps, as D̄
stands still while the suspension is arrested) and at its end, the trial hands
:meth:`ArchTimeline.observe` the spanning arches of its stationary particles (:func:`solver.trial.arch.spanning_arches`, the census rule of the
clog). An arch is the same arch as one of the previous observation when the centroids of their
wall-to-wall chains lie within :data:`MATCH_D` · d in z and in (minimum-image) y; a previous arch
left unmatched has broken, a new one unmatched has formed. Lifetimes are therefore resolved to
one observation interval (an arch that forms and breaks between two observations is not seen).

What breaks it: at each observation each arch's chain gets its **Coulomb utilisation** u, the
largest |F_t| / (μ F_n) over the contacts between its chain particles and between them and the
walls or ridges, from the contact springs ξ of the tangential history and the overlaps δ, with
the quasi-static forces of the contact law (:mod:`solver.dem.contact`: F_n = k_n δ = 4/3 Y* √(R*δ) δ,
|F_t| = k_t |ξ| = 8 G* √(R*δ) |ξ|), so u = 6 G* |ξ| / (μ Y* δ), dimensionless, 1 at the Coulomb
limit. An arch whose last observed u was ≥ :data:`SLIDING_U` broke **at the Coulomb limit** (a
contact slid); otherwise **below it** (a chain particle was knocked out or rolled, or the load
changed between observations).

Whether it broke at all: when an arch goes unmatched, each position its chain particles had at the
last sighting is looked up among the live particles (minimum image in y). If every one is still
occupied within :data:`STAY_D` · d the arch broke **in place**: its particles are where they were,
but they no longer form a stationary (|v| below the stationary fraction of ⟨v⟩) wall-to-wall
contact chain — a particle creeping or nudged, or a contact opened by less than the look-up
distance. Otherwise it broke with a particle **moved** away, the arch gone. Only the moved
breaks are arches that failed; ``moved_d`` (the largest such distance, in d) goes with each.
Standing arches (hysteresis): the census's arches flicker, since almost every break is in place.
So a **standing arch** outlives them: it forms with an arch at a place where none stands, and it
stands, seen or not, until an observation with positions finds one of its chain particles'
last-seen positions empty (the break *moved*). An arch seen again within :data:`MATCH_D` of a
standing one is that one. Its lifetime, formation to failure, is how long an arch at a place
really held; the counts ``standing_*`` of :meth:`ArchTimeline.summary` add to the census counts
above, they do not replace them.

How far across the span: a clog needs the arches at one place to block the whole period h, and
local arches need not (figure 9(a)). At each observation the arches are grouped by place (chain
centroids within :data:`SPAN_GROUP_D` · d in z). A group's **spanwise coverage** is the fraction
of [0, h) that the union of its members' spanwise extents [y − R, y + R] covers (all particles of
the spanning stationary sets, not only their chains; :func:`span_cover`). The timeline keeps the
largest coverage of any group per observation: its maximum over the trial (with its D̄ and
place) and its mean over the observations. Coverage 1 is a wall of arches across the span, and
0.13 is one particle's width (2R/h at h/d 15).

The solver does no I/O: :meth:`ArchTimeline.summary` returns plain
numbers for the trial record.
"""
from __future__ import annotations

import math

import numpy as np

from solver.dem.state import EMPTY, FIRST_BOX, LOWER_PLANE, UPPER_PLANE

#: observation interval (D̄ at the scene's nominal ⟨v⟩)
ARCH_EVERY_D = 0.25
#: chain centroids within this many d (z and y) are the same arch
MATCH_D = 0.5
#: Coulomb utilisation at or above which a contact is sliding (the spring is truncated to μF_n)
SLIDING_U = 0.99
#: arches kept in the record's event list (the summary counts them all)
MAX_EVENTS = 400
#: a chain particle's last position still occupied within this many d: the arch broke in place
STAY_D = 0.25
#: arches whose chain centroids lie within this many d in z block the span at one place
SPAN_GROUP_D = 1.0


def span_cover(y, radius: float, h: float) -> float:
    """Fraction of the periodic span [0, h) covered by the union of [y_i − R, y_i + R]
    (dimensionless, 0 for no particle, 1 when the intervals close the period)."""
    y = np.sort(np.mod(np.asarray(y, dtype=np.float64).ravel(), h))
    if len(y) == 0:
        return 0.0
    w = 2.0 * radius
    if w >= h:
        return 1.0
    gaps = np.diff(np.append(y, y[0] + h))        # centre-to-centre, around the period
    return float(h - np.maximum(gaps - w, 0.0).sum()) / h


def _gap_to_box(p, b, h):
    dx = max(b[0] - p[0], p[0] - b[1], 0.0)
    dz = max(b[4] - p[2], p[2] - b[5], 0.0)
    dy = min(max(b[2] - y, y - b[3], 0.0) for y in (p[1] - h, p[1], p[1] + h))
    return math.sqrt(dx * dx + dy * dy + dz * dz)


def coulomb_utilisation(rows, position, hist_partner, hist_xi, radius: float, *, x_lo: float,
                        x_hi: float, h: float, boxes, y_eff: float, g_eff: float,
                        mu: float) -> float:
    """Largest u = 6 G* |ξ| / (μ Y* δ) over the contacts among the particles ``rows`` (state rows)
    and between them and the planes or ridge boxes (module docstring); NaN when they have no
    contact with δ > 0 in the history, ∞ at μ = 0 with a loaded spring."""
    inside = set(int(r) for r in rows)
    boxes = np.asarray(boxes, dtype=np.float64).reshape(-1, 6)
    best = math.nan
    for i in inside:
        pi = position[i]
        for k in range(hist_partner.shape[1]):
            code = int(hist_partner[i, k])
            if code == EMPTY:
                continue
            if code >= 0:
                if code not in inside:
                    continue
                dr = pi - position[code]
                dr[1] -= h * round(dr[1] / h)
                delta = 2.0 * radius - math.sqrt(float(dr @ dr))
            elif code == LOWER_PLANE:
                delta = radius - (pi[0] - x_lo)
            elif code == UPPER_PLANE:
                delta = radius - (x_hi - pi[0])
            else:
                delta = radius - _gap_to_box(pi, boxes[FIRST_BOX - code], h)
            if delta <= 0.0:
                continue
            xi = float(np.sqrt((hist_xi[i, k] ** 2).sum()))
            u = 6.0 * g_eff * xi / (mu * y_eff * delta) if mu > 0 else (math.inf if xi else 0.0)
            best = u if math.isnan(best) else max(best, u)
    return best


class ArchTimeline:
    """Arches matched across observations (module docstring). ``d`` particle diameter (m),
    ``h`` the spanwise period (m)."""

    def __init__(self, d: float, h: float):
        self.d, self.h = float(d), float(h)
        self.open: list[dict] = []
        self.closed: list[dict] = []
        self.n_obs = 0
        self.max_spanning = 0
        self.first_D = math.nan
        self.cover_max, self.cover_max_D, self.cover_max_z = 0.0, math.nan, math.nan
        self.cover_sum, self.cover_obs = 0.0, 0
        self.standing: list[dict] = []      # {z, y, D_formed, pos} of the arches that stand
        self.failed: list[float] = []       # lifetimes (D̄) of the standing arches that failed
        self.n_standing = 0
        self.n_obs_D = math.nan             # D̄ of the last observation

    def observe(self, D: float, arches: list[dict], positions=None) -> None:
        """One observation at D̄ ``D``: ``arches``, each ``{"z": m, "y": m, "n": chain length,
        "u": Coulomb utilisation}`` and optionally ``"pos"`` (the chain's centres, (n, 3) m) and
        ``"members_y"`` (the spanwise centres of all its set's particles, m, for the coverage);
        ``positions``: the centres of all live particles (m), to tell a break in place from one
        with a particle moved (module docstring); None leaves the break's mode unknown."""
        if self.n_obs == 0:
            self.first_D = float(D)
        self.n_obs += 1
        self.n_obs_D = float(D)
        self._observe_cover(D, arches)
        self._observe_standing(D, arches, positions)
        self.max_spanning = max(self.max_spanning, len(arches))
        free = list(range(len(arches)))
        still_open = []
        for a in self.open:
            j = self._nearest(a, arches, free)
            if j is None:
                a["D_broken"] = float(D)
                a["moved_d"] = self._moved_d(a.pop("pos", None), positions)
                self.closed.append(a)
                continue
            free.remove(j)
            b = arches[j]
            a.update(z=b["z"], y=b["y"], n=int(b["n"]), u_last=float(b["u"]), D_last=float(D),
                     pos=b.get("pos"))
            if not math.isnan(b["u"]):
                a["u_max"] = b["u"] if math.isnan(a["u_max"]) else max(a["u_max"], b["u"])
            still_open.append(a)
        for j in free:
            b = arches[j]
            still_open.append({"D_formed": float(D), "D_last": float(D), "D_broken": math.nan,
                               "z": float(b["z"]), "y": float(b["y"]), "n": int(b["n"]),
                               "u_last": float(b["u"]), "u_max": float(b["u"]), "pos": b.get("pos")})
        self.open = still_open

    def _observe_standing(self, D, arches, positions) -> None:
        """Standing arches (module docstring): match, form, and fail the unseen ones that moved."""
        free = list(range(len(arches)))
        keep = []
        for a in self.standing:
            j = self._nearest(a, arches, free)
            if j is not None:
                free.remove(j)
                b = arches[j]
                a.update(z=float(b["z"]), y=float(b["y"]), pos=b.get("pos", a["pos"]))
                keep.append(a)
                continue
            moved = self._moved_d(a["pos"], positions)
            if moved > STAY_D:                 # a particle left: the arch failed
                self.failed.append(float(D) - a["D_formed"])
            else:                              # unseen but in place, or not known: it stands
                keep.append(a)
        for j in free:
            b = arches[j]
            keep.append({"z": float(b["z"]), "y": float(b["y"]), "D_formed": float(D),
                         "pos": b.get("pos")})
            self.n_standing += 1
        self.standing = keep

    def _observe_cover(self, D, arches) -> None:
        """The largest spanwise coverage of any place this observation (module docstring)."""
        with_y = [a for a in arches if "members_y" in a]
        if len(with_y) < len(arches):          # an observation without the members: not counted
            return
        best, z_best = 0.0, math.nan
        for a in sorted(with_y, key=lambda a: a["z"]):
            group = [b for b in with_y if abs(b["z"] - a["z"]) <= SPAN_GROUP_D * self.d]
            ys = np.concatenate([np.asarray(b["members_y"], dtype=np.float64).ravel() for b in group])
            c = span_cover(ys, 0.5 * self.d, self.h)
            if c > best:
                best, z_best = c, float(np.mean([b["z"] for b in group]))
        self.cover_obs += 1
        self.cover_sum += best
        if best > self.cover_max:
            self.cover_max, self.cover_max_D, self.cover_max_z = best, float(D), z_best

    def _moved_d(self, chain, positions) -> float:
        """The largest distance (d) from a chain particle's last position to the nearest live
        particle (minimum image in y); NaN when either is unknown."""
        if chain is None or positions is None:
            return math.nan
        chain = np.asarray(chain, dtype=np.float64).reshape(-1, 3)
        live = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
        if len(live) == 0:
            return math.inf
        worst = 0.0
        for c in chain:
            dr = live - c
            dr[:, 1] -= self.h * np.round(dr[:, 1] / self.h)
            worst = max(worst, float(np.sqrt((dr * dr).sum(axis=1)).min()))
        return worst / self.d

    def _nearest(self, a, arches, free):
        best, jbest = None, None
        for j in free:
            dz = abs(arches[j]["z"] - a["z"])
            dy = arches[j]["y"] - a["y"]
            dy = abs(dy - self.h * round(dy / self.h))
            if dz <= MATCH_D * self.d and dy <= MATCH_D * self.d:
                dist = math.hypot(dz, dy)
                if best is None or dist < best:
                    best, jbest = dist, j
        return jbest

    def summary(self) -> dict:
        """Counts, lifetimes (D̄; broken arches, resolved to one interval) and break causes, and the
        arches themselves (first :data:`MAX_EVENTS`, lengths in d)."""
        broken = self.closed
        life = [a["D_broken"] - a["D_formed"] for a in broken]
        at_limit = sum(1 for a in broken if a["u_last"] >= SLIDING_U)
        below = sum(1 for a in broken if a["u_last"] < SLIDING_U)
        moved = [a.get("moved_d", math.nan) for a in broken]
        events = sorted(broken + self.open, key=lambda a: a["D_formed"])[:MAX_EVENTS]
        return {
            "every_D": ARCH_EVERY_D, "match_d": MATCH_D, "sliding_u": SLIDING_U,
            "observations": self.n_obs, "first_D": self.first_D,
            "formed": len(broken) + len(self.open), "broken": len(broken),
            "open_at_end": len(self.open), "max_spanning": self.max_spanning,
            "lifetime_D_median": float(np.median(life)) if life else math.nan,
            "lifetime_D_max": float(max(life)) if life else math.nan,
            "broke_at_coulomb_limit": at_limit, "broke_below_coulomb_limit": below,
            "broke_unknown": len(broken) - at_limit - below,
            "stay_d": STAY_D,
            "broke_in_place": sum(1 for m in moved if m <= STAY_D),
            "broke_moved": sum(1 for m in moved if m > STAY_D),
            "broke_mode_unknown": sum(1 for m in moved if math.isnan(m)),
            "span_group_d": SPAN_GROUP_D,
            "span_cover_max": self.cover_max if self.cover_obs else math.nan,
            "span_cover_max_D": self.cover_max_D,
            "span_cover_max_z_d": self.cover_max_z / self.d,
            "span_cover_mean": self.cover_sum / self.cover_obs if self.cover_obs else math.nan,
            "span_cover_observations": self.cover_obs,
            "standing_formed": self.n_standing, "standing_failed": len(self.failed),
            "standing_at_end": len(self.standing),
            "standing_lifetime_D_median": float(np.median(self.failed)) if self.failed else math.nan,
            "standing_lifetime_D_max": float(max(self.failed)) if self.failed else math.nan,
            "standing_age_D_max_at_end": (float(max(self.n_obs_D - a["D_formed"] for a in self.standing))
                                          if self.standing else math.nan),
            "arches": [{"D_formed": a["D_formed"], "D_broken": a["D_broken"], "n": a["n"],
                        "z_d": a["z"] / self.d, "y_d": a["y"] / self.d, "u_last": a["u_last"],
                        "u_max": a["u_max"], "moved_d": a.get("moved_d", math.nan)}
                       for a in events],
        }

    # -- checkpoint ---------------------------------------------------------------------------
    def state_dict(self) -> dict:
        return {"open": [dict(a) for a in self.open], "closed": [dict(a) for a in self.closed],
                "n_obs": self.n_obs, "max_spanning": self.max_spanning, "first_D": self.first_D,
                "cover": [self.cover_max, self.cover_max_D, self.cover_max_z, self.cover_sum,
                          float(self.cover_obs)],
                "standing": [dict(a) for a in self.standing],
                "standing_failed": np.array(self.failed, dtype=np.float64),
                "standing_counts": [float(self.n_standing), self.n_obs_D]}

    def load_state_dict(self, s: dict) -> None:
        self.open = [dict(a) for a in s["open"]]
        self.closed = [dict(a) for a in s["closed"]]
        self.n_obs = int(s["n_obs"])
        self.max_spanning = int(s["max_spanning"])
        self.first_D = float(s["first_D"])
        if "standing" in s:           # a checkpoint from before the standing arches starts none
            self.standing = [dict(a) for a in s["standing"]]
            self.failed = [float(x) for x in s["standing_failed"]]
            self.n_standing = int(s["standing_counts"][0])
            self.n_obs_D = float(s["standing_counts"][1])
        if "cover" in s:              # a checkpoint from before the coverage starts it at zero
            c = [float(x) for x in s["cover"]]
            self.cover_max, self.cover_max_D, self.cover_max_z, self.cover_sum = c[:4]
            self.cover_obs = int(c[4])


def observe_arches(timeline: ArchTimeline, D: float, state, live, radius: float, *, v_ref: float,
                   v_frac: float, x_lo: float, x_hi: float, h: float, boxes, y_eff: float,
                   g_eff: float, mu: float) -> None:
    """Census the stationary particles of ``state`` (rows ``live``) and hand their spanning arches,
    with each chain's centroid and Coulomb utilisation, to ``timeline``."""
    from .arch import spanning_arches, stationary
    still = live[stationary(state.velocity[live], v_ref, v_frac)]
    pos = state.position[still]
    found = []
    for a in spanning_arches(pos, radius, x_lo=x_lo, x_hi=x_hi, h=h, boxes=boxes):
        rows = still[a["chain"]]
        c = pos[a["chain"]]
        ang = 2.0 * math.pi * c[:, 1] / h              # periodic mean of y
        y = (math.atan2(np.sin(ang).mean(), np.cos(ang).mean()) / (2.0 * math.pi) * h) % h
        u = coulomb_utilisation(rows, state.position, state.hist_partner, state.hist_xi, radius,
                                x_lo=x_lo, x_hi=x_hi, h=h, boxes=boxes, y_eff=y_eff,
                                g_eff=g_eff, mu=mu)
        found.append({"z": float(c[:, 2].mean()), "y": float(y), "n": len(a["chain"]), "u": u,
                      "pos": c.copy(), "members_y": pos[a["members"], 1].copy()})
    timeline.observe(D, found, positions=state.position[live])


__all__ = ["ArchTimeline", "coulomb_utilisation", "observe_arches", "span_cover", "ARCH_EVERY_D",
           "MATCH_D", "SLIDING_U", "MAX_EVENTS", "STAY_D", "SPAN_GROUP_D"]
