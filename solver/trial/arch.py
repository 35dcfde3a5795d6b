"""Arch census at clog: how many particles span the constriction (Di Vaira et al. 2023, §4.2,
figure 14: n = 2 or 3 at w/d 1.8, n = 4 at w/d 2.4–2.6; compare n = ⌈w/d⌉ + 1).

:func:`arch_census` reads the particle state at the end of a clogged trial:

1. **Stationary** particles: speed below ``v_frac`` · ⟨v⟩ (the clog criterion's v_stop fraction).
2. **Contacts**: two stationary particles whose surfaces are within ``gap_tol_d`` · d (centre
   distance ≤ d(1 + gap_tol_d), minimum image in the periodic y); a particle **touches the lower
   (upper) wall** when its surface is within the same gap of the lower (upper) recessed plane or
   of a ridge attached to it (a ridge box that starts on the plane). The tolerance (default
   0.05 d, the overlap limit of the trial's health check) takes in particles held a DLVO gap
   apart as well as those in contact.
3. **Spanning sets**: the connected sets of stationary particles (through contacts) that hold a
   particle touching each wall. The **arch** is taken in the most downstream such set (the one
   that stops the flow: everything downstream of it still moves), as its shortest wall-to-wall
   contact chain (breadth-first from the particles touching the lower wall); ``n`` is the
   number of particles on that chain.

Returns ``{"n": n or 0 when no set spans the gap, "z_d": mean z of the chain / d, "x_span_d":
lower/upper extent of the chain / d, "set_size": particles in that spanning set,
"n_spanning_sets", "n_stationary"}``. SI lengths in, plain numbers out.
"""
from __future__ import annotations

from collections import deque

import numpy as np
from scipy.spatial import cKDTree

GAP_TOL_D = 0.05
V_FRAC = 0.01


def _wall_touch(pos, R, x_lo, x_hi, boxes, h, tol):
    """(touches lower, touches upper) per particle: the recessed planes and the ridge boxes
    attached to each ((n, 6) xlo, xhi, ylo, yhi, zlo, zhi; y images over the period h)."""
    lo = pos[:, 0] - R <= x_lo + tol
    up = x_hi - pos[:, 0] - R <= tol
    for b in np.asarray(boxes, dtype=np.float64).reshape(-1, 6):
        dx = np.maximum(np.maximum(b[0] - pos[:, 0], pos[:, 0] - b[1]), 0.0)
        dz = np.maximum(np.maximum(b[4] - pos[:, 2], pos[:, 2] - b[5]), 0.0)
        dy = np.full(len(pos), np.inf)
        for s in (-h, 0.0, h):
            y = pos[:, 1] + s
            dy = np.minimum(dy, np.maximum(np.maximum(b[2] - y, y - b[3]), 0.0))
        near = np.sqrt(dx * dx + dy * dy + dz * dz) - R <= tol
        if abs(b[0] - x_lo) <= 1e-12 * max(1.0, abs(x_hi)):
            lo |= near
        elif abs(b[1] - x_hi) <= 1e-12 * max(1.0, abs(x_hi)):
            up |= near
    return lo, up


def _contacts(pos, R, h, tol):
    """Adjacency lists of the particles within centre distance 2R + tol (y periodic over h)."""
    n = len(pos)
    adj = [[] for _ in range(n)]
    if n < 2:
        return adj
    data = pos - pos.min(0)
    data[:, 1] = np.mod(pos[:, 1], h)
    data[data[:, 1] >= h, 1] = 0.0
    ext = data.max(0)
    box = np.array([ext[0] + 4 * R + 1.0, h, ext[2] + 4 * R + 1.0])
    pairs = cKDTree(data, boxsize=box).query_pairs(2 * R + tol, output_type="ndarray")
    for i, j in pairs:
        adj[int(i)].append(int(j))
        adj[int(j)].append(int(i))
    return adj


def _components(adj):
    comp = np.full(len(adj), -1)
    c = 0
    for s in range(len(adj)):
        if comp[s] >= 0:
            continue
        comp[s] = c
        q = [s]
        while q:
            u = q.pop()
            for v in adj[u]:
                if comp[v] < 0:
                    comp[v] = c
                    q.append(v)
        c += 1
    return comp


def _shortest_chain(adj, members, lo, up):
    """Fewest-particle contact chain from a lower- to an upper-touching particle within
    ``members`` (breadth-first from every lower-touching member at once)."""
    inside = np.zeros(len(adj), dtype=bool)
    inside[members] = True
    prev = {int(s): -1 for s in members if lo[s]}
    q = deque(prev)
    while q:
        u = q.popleft()
        if up[u]:
            chain = [u]
            while prev[chain[-1]] >= 0:
                chain.append(prev[chain[-1]])
            return chain[::-1]
        for v in adj[u]:
            if inside[v] and v not in prev:
                prev[v] = u
                q.append(v)
    return []


def stationary(velocity, v_ref: float, v_frac: float = V_FRAC) -> np.ndarray:
    """Indices of the particles slower than ``v_frac`` · ``v_ref`` (the clog criterion's rule)."""
    vel = np.asarray(velocity, dtype=np.float64).reshape(-1, 3)
    return np.flatnonzero(np.sqrt((vel * vel).sum(1)) < v_frac * v_ref)


def spanning_arches(pos, radius: float, *, x_lo: float, x_hi: float, h: float, boxes,
                    gap_tol_d: float = GAP_TOL_D) -> list[dict]:
    """Every connected set of the particles at ``pos`` (already the stationary ones) that touches
    both walls (module docstring, steps 2–3), upstream to downstream: ``{"chain": indices into
    ``pos`` of its shortest wall-to-wall chain, "members": indices of the set, "z_front": the
    largest z of its wall-touching particles (m)}``."""
    p = np.asarray(pos, dtype=np.float64).reshape(-1, 3)
    if len(p) < 1:
        return []
    tol = gap_tol_d * 2.0 * radius
    lo, up = _wall_touch(p, radius, x_lo, x_hi, boxes, h, tol)
    adj = _contacts(p, radius, h, tol)
    comp = _components(adj)
    out = []
    for c in np.unique(comp):
        m = comp == c
        if not (lo[m].any() and up[m].any()):
            continue
        members = np.flatnonzero(m)
        out.append({"chain": _shortest_chain(adj, members, lo, up), "members": members,
                    "z_front": float(p[m & (lo | up), 2].max())})
    return sorted(out, key=lambda a: a["z_front"])


def arch_census(pos, velocity, radius: float, *, x_lo: float, x_hi: float, h: float, boxes,
                v_ref: float, gap_tol_d: float = GAP_TOL_D, v_frac: float = V_FRAC) -> dict:
    """The arch at the end of a clogged trial (module docstring). ``pos``, ``velocity``: (n, 3)
    SI of the particles present; ``radius`` R (m); ``x_lo``/``x_hi``: the recessed planes;
    ``h``: the spanwise period; ``boxes``: (n, 6) ridge boxes (m); ``v_ref``: ⟨v⟩ (m s⁻¹)."""
    pos = np.asarray(pos, dtype=np.float64).reshape(-1, 3)
    d = 2.0 * radius
    still = stationary(velocity, v_ref, v_frac)
    out = {"n": 0, "z_d": float("nan"), "x_span_d": [float("nan"), float("nan")], "set_size": 0,
           "n_spanning_sets": 0, "n_stationary": int(len(still)), "gap_tol_d": gap_tol_d,
           "v_frac": v_frac}
    p = pos[still]
    spanning = spanning_arches(p, radius, x_lo=x_lo, x_hi=x_hi, h=h, boxes=boxes,
                               gap_tol_d=gap_tol_d)
    out["n_spanning_sets"] = len(spanning)
    if not spanning:
        return out
    # the most downstream spanning set: the largest z among its wall-touching particles
    a = max(spanning, key=lambda a: a["z_front"])
    chain = a["chain"]
    out.update(n=len(chain), z_d=float(p[chain, 2].mean() / d),
               x_span_d=[float(p[chain, 0].min() / d), float(p[chain, 0].max() / d)],
               set_size=int(len(a["members"])))
    return out
