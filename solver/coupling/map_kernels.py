"""Compiled loops of the particle → node mapping (:mod:`solver.coupling.mapping`, which documents
the conventions, the line-segment map and the sharing rule): building the segments and their ε,
the near flags, Σε, scatter of B and u_s, gather of force and torque, and clearing. Serial on
purpose (docs/perf-notes.md); lattice units throughout."""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..lbm.psm import eps_node, psm_weight, visit_radius

__all__ = ["_gather_into", '_irange', '_wrap', '_segments', '_build', '_expand', '_near_flags', '_sum_eps', '_scatter_own', '_scatter_shared', '_scatter_all', '_scatter_tclb', '_gather', '_gather_clear', '_clear', '_clear_fields']


@njit(cache=True)
def _irange(c, R, off, n, wrap):
    """Index range [lo, hi] of node centres (i + 0.5 − off) within c ± (R + 1); clipped if not wrap."""
    lo = int(math.ceil(c - R - 1.5 + off))       # math, not np: numba-cuda has no scalar np.ceil/floor
    hi = int(math.floor(c + R + 0.5 + off))
    if not wrap:
        if lo < 0:
            lo = 0
        if hi > n - 1:
            hi = n - 1
    return lo, hi


@njit(cache=True)
def _wrap(i, n):
    r = i % n
    if r < 0:
        r += n
    return r


@njit(cache=True)
def _segments(p, pos, rad, nx, ny, nz, ox, pz, method, write, s0, e0,
              seg_base, seg_k0, seg_len, seg_start, seg_d):
    """Count (write=False) or write (from segment s0 / entry e0) particle p's line segments.
    Returns (n_segments, n_entries). O(lines), no per-node work."""
    cx = pos[p, 0]
    cy = pos[p, 1]
    cz = pos[p, 2]
    R = rad[p]
    r_out = visit_radius(R, method)
    r_out2 = r_out * r_out
    Rb = r_out - 1.0 if r_out - 1.0 > R else R     # _irange covers R + 1: wider only for "tclb"
    ilo, ihi = _irange(cx, Rb, ox, nx, False)
    jlo, jhi = _irange(cy, Rb, 0.0, ny, True)
    ns = 0
    ne = 0
    for i in range(ilo, ihi + 1):
        dx = i + 0.5 - ox - cx
        for jj in range(jlo, jhi + 1):
            dy = jj + 0.5 - cy
            rem = r_out2 - dx * dx - dy * dy
            if rem <= 0.0:
                continue
            hw = np.sqrt(rem)
            klo = int(np.ceil(cz - 0.5 - hw))
            khi = int(np.floor(cz - 0.5 + hw))
            if not pz:
                if klo < 0:
                    klo = 0
                if khi > nz - 1:
                    khi = nz - 1
            if khi < klo:
                continue
            if write:
                s = s0 + ns
                seg_base[s] = (i * ny + _wrap(jj, ny)) * nz
                seg_k0[s] = klo
                seg_len[s] = khi - klo + 1
                seg_start[s] = e0 + ne
                seg_d[s, 0] = dx
                seg_d[s, 1] = dy
                seg_d[s, 2] = klo + 0.5 - cz
            ns += 1
            ne += khi - klo + 1
    return ns, ne


@njit(cache=True)
def _build(pos, rad, nx, ny, nz, ox, pz, method, nsub, mask, use_mask, wall_lines):
    """Serial on purpose: the whole build is O(entries), cheaper than a parallel region entered
    right after the LBM's parallel kernel (its worker threads have to be rescheduled;
    docs/perf-notes.md); see ``Coupler``."""
    n = pos.shape[0]
    nseg = np.zeros(n, dtype=np.int64)
    nent = np.zeros(n, dtype=np.int64)
    di = np.zeros(1, dtype=np.int64)
    dd = np.zeros((1, 3))
    for p in range(n):
        a, b = _segments(p, pos, rad, nx, ny, nz, ox, pz, method, False, 0, 0, di, di, di, di, dd)
        nseg[p] = a
        nent[p] = b
    seg_ptr = np.zeros(n + 1, dtype=np.int64)
    offsets = np.zeros(n + 1, dtype=np.int64)
    for p in range(n):
        seg_ptr[p + 1] = seg_ptr[p] + nseg[p]
        offsets[p + 1] = offsets[p] + nent[p]
    S = seg_ptr[n]
    seg_base = np.empty(S, dtype=np.int64)
    seg_k0 = np.empty(S, dtype=np.int64)
    seg_len = np.empty(S, dtype=np.int64)
    seg_start = np.empty(S, dtype=np.int64)
    seg_d = np.empty((S, 3))
    eps = np.empty(offsets[n])
    for p in range(n):
        _segments(p, pos, rad, nx, ny, nz, ox, pz, method, True, seg_ptr[p], offsets[p],
                  seg_base, seg_k0, seg_len, seg_start, seg_d)
        R = rad[p]
        for s in range(seg_ptr[p], seg_ptr[p + 1]):
            dx = seg_d[s, 0]
            dy = seg_d[s, 1]
            dz0 = seg_d[s, 2]
            e0 = seg_start[s]
            base = seg_base[s]
            k0 = seg_k0[s]
            walls = use_mask and wall_lines[base // nz] != 0
            for q in range(seg_len[s]):
                e = eps_node(dx, dy, dz0 + q, R, method, nsub)
                if walls:
                    k = k0 + q
                    if pz:
                        k = _wrap(k, nz)
                    if mask[base + k]:
                        e = 0.0
                eps[e0 + q] = e
    return offsets, seg_ptr, seg_base, seg_k0, seg_len, seg_start, seg_d, eps


@njit(cache=True)
def _expand(seg_base, seg_k0, seg_len, seg_start, seg_d, nz, pz, nnz):
    node = np.empty(nnz, dtype=np.int64)
    rel = np.empty((nnz, 3))
    for s in range(seg_base.shape[0]):
        for q in range(seg_len[s]):
            e = seg_start[s] + q
            k = seg_k0[s] + q
            if pz:
                k = _wrap(k, nz)
            node[e] = seg_base[s] + k
            rel[e, 0] = seg_d[s, 0]
            rel[e, 1] = seg_d[s, 1]
            rel[e, 2] = seg_d[s, 2] + q
    return node, rel


@njit(cache=True)
def _near_flags(pos, rad, method, ny, nz, pz):
    """near[p] = 1 if particle p's node set can overlap another particle's: centre distance
    (minimum image in y, and in z when it wraps) ≤ r_out,p + r_out,q, with r_out the radius of
    the node-centre ball that ``_segments`` visits (a node with ε_p > 0 lies within it).
    Sweep over the particles sorted by z: O(n log n + pairs within one z-slab), no per-node work.
    Conservative (a tiny margin): a false "near" only costs the Σε workspace path."""
    n = pos.shape[0]
    near = np.zeros(n, dtype=np.uint8)
    if n < 2:
        return near
    ro = np.empty(n)
    rmax = 0.0
    for p in range(n):
        R = rad[p]
        ro[p] = visit_radius(R, method)
        if ro[p] > rmax:
            rmax = ro[p]
    zc = np.empty(n)
    for p in range(n):
        zc[p] = pos[p, 2] - nz * np.floor(pos[p, 2] / nz) if pz else pos[p, 2]
    order = np.argsort(zc)
    reach = 2.0 * rmax + 1e-9
    for a in range(n):
        p = order[a]
        for b in range(1, n):
            c = a + b
            if c >= n:
                if not pz:
                    break
                c -= n
                dzs = zc[order[c]] + nz - zc[p]
            else:
                dzs = zc[order[c]] - zc[p]
            if dzs > reach:
                break
            q = order[c]
            dx = pos[p, 0] - pos[q, 0]
            dy = pos[p, 1] - pos[q, 1]
            dy -= ny * np.floor(dy / ny + 0.5)
            dz = pos[p, 2] - pos[q, 2]
            if pz:
                dz -= nz * np.floor(dz / nz + 0.5)
            lim = (ro[p] + ro[q]) * (1.0 + 1e-12) + 1e-9
            if dx * dx + dy * dy + dz * dz <= lim * lim:
                near[p] = 1
                near[q] = 1
    return near


@njit(cache=True)
def _sum_eps(seg_ptr, seg_base, seg_k0, seg_len, seg_start, eps, nz, pz, near, eps_field):
    """Σε per node over the particles flagged ``near`` (serial: shared nodes would race). The
    others cover nodes no other particle covers: their Σε is their own ε."""
    n = seg_ptr.shape[0] - 1
    for p in range(n):
        if not near[p]:
            continue
        for s in range(seg_ptr[p], seg_ptr[p + 1]):
            base = seg_base[s]
            k0 = seg_k0[s]
            e0 = seg_start[s]
            L = seg_len[s]
            if pz and (k0 < 0 or k0 + L > nz):
                for q in range(L):
                    eps_field[base + _wrap(k0 + q, nz)] += eps[e0 + q]
            else:
                for q in range(L):
                    eps_field[base + k0 + q] += eps[e0 + q]


@njit(cache=True)
def _scatter_own(seg_ptr, seg_base, seg_k0, seg_len, seg_start, seg_d, eps, nz, pz, near,
                 vel, omg, tau, weighting, eps_field, B, us, ns, cs, share):
    """Shares for every entry; B and u_s (plain stores) at the nodes a particle has to itself
    (share exactly 1). Such a node belongs to exactly one particle, so the order does not matter
    (serial on purpose, see ``_build``). Σε at a node is read from the workspace for ``near``
    particles and is the particle's own ε otherwise (the same number: 0 + ε = ε, ε/ε = 1).
    Shared nodes (0 < share < 1) are left to ``_scatter_shared``."""
    n = seg_ptr.shape[0] - 1
    for p in range(n):
        vx = vel[p, 0]
        vy = vel[p, 1]
        vz = vel[p, 2]
        wx = omg[p, 0]
        wy = omg[p, 1]
        wz = omg[p, 2]
        shared_ok = near[p] != 0
        for s in range(seg_ptr[p], seg_ptr[p + 1]):
            base = seg_base[s]
            k0 = seg_k0[s]
            e0 = seg_start[s]
            rx = seg_d[s, 0]
            ry = seg_d[s, 1]
            rz0 = seg_d[s, 2]
            wrap = pz and (k0 < 0 or k0 + seg_len[s] > nz)
            # along the segment only rz changes: u_s = v + ω × r is linear in q
            ux0 = vx + wy * rz0 - wz * ry
            uy0 = vy + wz * rx - wx * rz0
            uz = vz + wx * ry - wy * rx
            for q in range(seg_len[s]):
                m = base + (_wrap(k0 + q, nz) if wrap else k0 + q)
                ep = eps[e0 + q]
                es = eps_field[m] if shared_ok else ep
                sh = ep / es if es > 0.0 else 0.0
                share[e0 + q] = sh
                if sh == 1.0:
                    us[m * ns] = ux0 + wy * q
                    us[m * ns + cs] = uy0 - wx * q
                    us[m * ns + 2 * cs] = uz
                    ec = es if es < 1.0 else 1.0
                    B[m] = psm_weight(ec, tau, weighting)


@njit(cache=True)
def _scatter_shared(seg_ptr, seg_base, seg_k0, seg_len, seg_start, seg_d, eps, nz, pz, near,
                    vel, omg, tau, weighting, eps_field, B, us, ns, cs, share):
    """Serial pass over the shared entries (0 ≤ share < 1 at a node with Σε > 0; only ``near``
    particles have any): u_s += share·(v + ω × r), B = B(min(Σε, 1)) — the ε-weighted mean
    solid velocity."""
    n = seg_ptr.shape[0] - 1
    for p in range(n):
        if not near[p]:
            continue
        for s in range(seg_ptr[p], seg_ptr[p + 1]):
            e0 = seg_start[s]
            L = seg_len[s]
            hit = False
            for q in range(L):
                if share[e0 + q] < 1.0:
                    hit = True
                    break
            if not hit:
                continue
            base = seg_base[s]
            k0 = seg_k0[s]
            rx = seg_d[s, 0]
            ry = seg_d[s, 1]
            rz0 = seg_d[s, 2]
            wrap = pz and (k0 < 0 or k0 + L > nz)
            for q in range(L):
                sh = share[e0 + q]
                if sh == 1.0:
                    continue
                m = base + (_wrap(k0 + q, nz) if wrap else k0 + q)
                es = eps_field[m]
                if es <= 0.0:
                    continue
                rz = rz0 + q
                us[m * ns] += sh * (vel[p, 0] + omg[p, 1] * rz - omg[p, 2] * ry)
                us[m * ns + cs] += sh * (vel[p, 1] + omg[p, 2] * rx - omg[p, 0] * rz)
                us[m * ns + 2 * cs] += sh * (vel[p, 2] + omg[p, 0] * ry - omg[p, 1] * rx)
                ec = es if es < 1.0 else 1.0
                B[m] = psm_weight(ec, tau, weighting)


@njit(cache=True)
def _scatter_all(seg_ptr, seg_base, seg_k0, seg_len, seg_start, seg_d, eps, nz, pz, near,
                 vel, omg, tau, weighting, eps_field, B, us, ns, cs, share):
    """Σε per node (near particles), then the single-owner nodes, then the shared ones."""
    _sum_eps(seg_ptr, seg_base, seg_k0, seg_len, seg_start, eps, nz, pz, near, eps_field)
    _scatter_own(seg_ptr, seg_base, seg_k0, seg_len, seg_start, seg_d, eps, nz, pz, near,
                 vel, omg, tau, weighting, eps_field, B, us, ns, cs, share)
    _scatter_shared(seg_ptr, seg_base, seg_k0, seg_len, seg_start, seg_d, eps, nz, pz, near,
                    vel, omg, tau, weighting, eps_field, B, us, ns, cs, share)


@njit(cache=True)
def _scatter_tclb(seg_ptr, seg_base, seg_k0, seg_len, seg_start, seg_d, eps, nz, pz, vel, omg,
                  tau, weighting, eps_field, count, B, us, ns, cs, share, split=False):
    """The sharing rule of the paper's own PSM code (TCLB ``models/particles/d3q27_PSM``, read
    2026-12-24; an ablation, docs/design.md §8): every particle whose centre lies within R + √3
    of a node takes part there, covering it or not. B = B(min(Σε, 1)); the solid velocity is the
    plain mean of their velocities v + ω × r (not ε-weighted); each of them receives the node's
    whole force (share 1 wherever Σε > 0, so forces at shared nodes count once per particle).
    With ``split`` (mapping "tclb_split") the force is split by ε share instead, ε_p / Σε, as
    :func:`_scatter_all` does, so it counts once. Serial. ``count`` (flat, grid.size, zero on entry) is zero again on return; the workspace
    ``eps_field`` is cleared with B and u_s (the map's ``near`` flags are all 1)."""
    n = seg_ptr.shape[0] - 1
    for p in range(n):                       # Σε and the number of particles per node
        for s in range(seg_ptr[p], seg_ptr[p + 1]):
            base = seg_base[s]
            k0 = seg_k0[s]
            e0 = seg_start[s]
            for q in range(seg_len[s]):
                m = base + (_wrap(k0 + q, nz) if pz else k0 + q)
                eps_field[m] += eps[e0 + q]
                count[m] += 1.0
    for p in range(n):
        for s in range(seg_ptr[p], seg_ptr[p + 1]):
            base = seg_base[s]
            k0 = seg_k0[s]
            e0 = seg_start[s]
            rx = seg_d[s, 0]
            ry = seg_d[s, 1]
            rz0 = seg_d[s, 2]
            for q in range(seg_len[s]):
                m = base + (_wrap(k0 + q, nz) if pz else k0 + q)
                es = eps_field[m]
                if es <= 0.0:
                    share[e0 + q] = 0.0
                    continue
                share[e0 + q] = eps[e0 + q] / es if split else 1.0
                rz = rz0 + q
                c = count[m]
                us[m * ns] += (vel[p, 0] + omg[p, 1] * rz - omg[p, 2] * ry) / c
                us[m * ns + cs] += (vel[p, 1] + omg[p, 2] * rx - omg[p, 0] * rz) / c
                us[m * ns + 2 * cs] += (vel[p, 2] + omg[p, 0] * ry - omg[p, 1] * rx) / c
                B[m] = psm_weight(es if es < 1.0 else 1.0, tau, weighting)
    for s in range(seg_base.shape[0]):
        base = seg_base[s]
        k0 = seg_k0[s]
        for q in range(seg_len[s]):
            count[base + (_wrap(k0 + q, nz) if pz else k0 + q)] = 0.0


@njit(cache=True)
def _gather_into(seg_ptr, seg_base, seg_k0, seg_len, seg_start, seg_d, w, nz, pz, F, ns, cs,
                 clear, near, eps_field, B, us):
    """Per particle Σ w·F and Σ w·(r × F) over its nodes (entries with w = 0 are not read); with
    ``clear``, also :func:`_clear_fields` at the same nodes in the same pass (right after the LBM
    step every one of these nodes is out of cache: one pass fetches its F, B and u_s lines
    together instead of two passes)."""
    n = seg_ptr.shape[0] - 1
    force = np.zeros((n, 3))
    torque = np.zeros((n, 3))
    for p in range(n):
        clr = clear and near[p] != 0
        fx = 0.0
        fy = 0.0
        fz = 0.0
        tx = 0.0
        ty = 0.0
        tz = 0.0
        for s in range(seg_ptr[p], seg_ptr[p + 1]):
            base = seg_base[s]
            k0 = seg_k0[s]
            e0 = seg_start[s]
            rx = seg_d[s, 0]
            ry = seg_d[s, 1]
            rz0 = seg_d[s, 2]
            wrap = pz and (k0 < 0 or k0 + seg_len[s] > nz)
            for q in range(seg_len[s]):
                m = base + (_wrap(k0 + q, nz) if wrap else k0 + q)
                if clear:
                    if clr:
                        eps_field[m] = 0.0
                    B[m] = 0.0
                    us[m * ns] = 0.0
                    us[m * ns + cs] = 0.0
                    us[m * ns + 2 * cs] = 0.0
                sh = w[e0 + q]
                if sh == 0.0:          # ε = 0 entry: B = 0 there, the LBM's F is not valid
                    continue
                gx = sh * F[m * ns]
                gy = sh * F[m * ns + cs]
                gz = sh * F[m * ns + 2 * cs]
                rz = rz0 + q
                fx += gx
                fy += gy
                fz += gz
                tx += ry * gz - rz * gy
                ty += rz * gx - rx * gz
                tz += rx * gy - ry * gx
        force[p, 0] = fx
        force[p, 1] = fy
        force[p, 2] = fz
        torque[p, 0] = tx
        torque[p, 1] = ty
        torque[p, 2] = tz
    return force, torque


@njit(cache=True)
def _gather(seg_ptr, seg_base, seg_k0, seg_len, seg_start, seg_d, w, nz, pz, F, ns, cs):
    """Per particle Σ w·F and Σ w·(r × F) over its nodes (:func:`_gather_into`, no clearing)."""
    none = np.zeros(0)
    return _gather_into(seg_ptr, seg_base, seg_k0, seg_len, seg_start, seg_d, w, nz, pz, F, ns,
                        cs, False, np.zeros(0, dtype=np.uint8), none, none, none)


@njit(cache=True)
def _gather_clear(seg_ptr, seg_base, seg_k0, seg_len, seg_start, seg_d, w, nz, pz, F, ns, cs,
                  near, eps_field, B, us):
    """:func:`_gather` (the same bits) and :func:`_clear_fields` in one pass (:func:`_gather_into`)."""
    return _gather_into(seg_ptr, seg_base, seg_k0, seg_len, seg_start, seg_d, w, nz, pz, F, ns,
                        cs, True, near, eps_field, B, us)


@njit(cache=True)
def _clear(seg_base, seg_k0, seg_len, nz, pz, arr, ns, cs, ncomp):
    """Zero ``ncomp`` components (stride cs) of arr at every mapped node (node stride ns)."""
    for s in range(seg_base.shape[0]):
        base = seg_base[s]
        k0 = seg_k0[s]
        L = seg_len[s]
        wrap = pz and (k0 < 0 or k0 + L > nz)
        for q in range(L):
            m = base + (_wrap(k0 + q, nz) if wrap else k0 + q)
            for c in range(ncomp):
                arr[m * ns + c * cs] = 0.0


@njit(cache=True)
def _clear_fields(seg_ptr, seg_base, seg_k0, seg_len, nz, pz, near, eps_field, B, us, ns, cs):
    """One pass over the mapped nodes zeroing B and the 3 components of u_s, and Σε where a
    ``near`` particle put it (the others never write the workspace)."""
    n = seg_ptr.shape[0] - 1
    for p in range(n):
        clr = near[p] != 0
        for s in range(seg_ptr[p], seg_ptr[p + 1]):
            base = seg_base[s]
            k0 = seg_k0[s]
            L = seg_len[s]
            wrap = pz and (k0 < 0 or k0 + L > nz)
            for q in range(L):
                m = base + (_wrap(k0 + q, nz) if wrap else k0 + q)
                if clr:
                    eps_field[m] = 0.0
                B[m] = 0.0
                us[m * ns] = 0.0
                us[m * ns + cs] = 0.0
                us[m * ns + 2 * cs] = 0.0
