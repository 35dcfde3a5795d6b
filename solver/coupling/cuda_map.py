"""Device kernels of the particle ↔ node exchange for the CUDA backend (the rules of
:mod:`solver.coupling.mapping`: ε per node from :func:`solver.lbm.psm.eps_node`, ε = min(Σε, 1),
B = B(ε, τ), u_s the ε-weighted mean of v + ω × r, the node's force split back with ε_p/Σε).

One thread block per particle; its threads walk the particle's bounding box of nodes (the index
range of :func:`solver.coupling.map_kernels._irange`, compiled as a device function; y wraps, z
wraps when periodic, x is clipped) and compute each node's ε with the device-compiled
``eps_node``. Per coupled step:

1. :func:`map_eps`: Σε and Σ ε·(v + ω × r) per node by atomic adds (wall nodes get ε = 0);
2. :func:`map_finish`: B = B(min(Σε, 1), τ) and u_s = Σ ε u / Σε at the covered nodes;
3. (the LBM step writes the force density at every node with B > 0);
4. :func:`gather`: per particle Σ share·F and Σ share·(r × F), share = ε_p/Σε, reduced in the
   block in a fixed order;
5. :func:`clear`: Σε, the velocity sums, B and u_s back to zero on the box (before the next map).

The atomic adds make Σε at a node shared by two particles order-dependent in the last bit (a
node one particle covers alone gets exactly its ε); everything else is in a fixed order. The
particle arrays: ``P`` (n, 10) float64 per particle: centre (3, lattice units, lower recessed
plane at x = 0), mapped radius, velocity (3, δx/δt), angular velocity (3, 1/δt); ``out`` (n, 6):
force and torque (lattice units).
"""
from __future__ import annotations

from numba import cuda, float64

from solver.coupling import map_kernels as _mk
from solver.lbm.cuda_node import b_weight, device, eps_node

#: threads per particle block (a power of two: the gather's tree reduction)
BLOCK = 64

_irange = device(_mk._irange)
_wrap = device(_mk._wrap)


@cuda.jit(device=True)
def _box(P, p, nx, ny, nz, ox, pz):
    ilo, ihi = _irange(P[p, 0], P[p, 3], ox, nx, False)
    jlo, jhi = _irange(P[p, 1], P[p, 3], 0.0, ny, True)
    klo, khi = _irange(P[p, 2], P[p, 3], 0.0, nz, pz)
    return ilo, jlo, klo, ihi - ilo + 1, jhi - jlo + 1, khi - klo + 1


@cuda.jit(device=True)
def _node(t, ilo, jlo, klo, by, bz, ny, nz, pz):
    """Box entry t → (i, unwrapped j, unwrapped k, flat node index)."""
    i = ilo + t // (by * bz)
    r = t % (by * bz)
    jj = jlo + r // bz
    kk = klo + r % bz
    k = _wrap(kk, nz) if pz else kk
    return i, jj, kk, (i * ny + _wrap(jj, ny)) * nz + k


@cuda.jit
def map_eps(P, nx, ny, nz, ox, pz, method, nsub, solid, eps_sum, usacc):
    p = cuda.blockIdx.x
    if p >= P.shape[0]:
        return
    S = nx * ny * nz
    ilo, jlo, klo, bx, by, bz = _box(P, p, nx, ny, nz, ox, pz)
    if bx <= 0 or by <= 0 or bz <= 0:
        return
    t = cuda.threadIdx.x
    while t < bx * by * bz:
        i, jj, kk, m = _node(t, ilo, jlo, klo, by, bz, ny, nz, pz)
        rx = i + 0.5 - ox - P[p, 0]
        ry = jj + 0.5 - P[p, 1]
        rz = kk + 0.5 - P[p, 2]
        e = eps_node(rx, ry, rz, P[p, 3], method, nsub)
        if e > 0.0 and solid[m] == 0:
            cuda.atomic.add(eps_sum, m, e)
            cuda.atomic.add(usacc, m, e * (P[p, 4] + P[p, 8] * rz - P[p, 9] * ry))
            cuda.atomic.add(usacc, S + m, e * (P[p, 5] + P[p, 9] * rx - P[p, 7] * rz))
            cuda.atomic.add(usacc, 2 * S + m, e * (P[p, 6] + P[p, 7] * ry - P[p, 8] * rx))
        t += cuda.blockDim.x


@cuda.jit
def map_finish(P, nx, ny, nz, ox, pz, tau, eps_sum, usacc, B, us):
    p = cuda.blockIdx.x
    if p >= P.shape[0]:
        return
    S = nx * ny * nz
    ilo, jlo, klo, bx, by, bz = _box(P, p, nx, ny, nz, ox, pz)
    if bx <= 0 or by <= 0 or bz <= 0:
        return
    t = cuda.threadIdx.x
    while t < bx * by * bz:
        i, jj, kk, m = _node(t, ilo, jlo, klo, by, bz, ny, nz, pz)
        es = eps_sum[m]
        if es > 0.0:          # every particle covering m writes the same values
            B[m] = b_weight(es if es < 1.0 else 1.0, tau)
            us[m] = usacc[m] / es
            us[S + m] = usacc[S + m] / es
            us[2 * S + m] = usacc[2 * S + m] / es
        t += cuda.blockDim.x


@cuda.jit
def gather(P, nx, ny, nz, ox, pz, method, nsub, solid, eps_sum, fout, out):
    p = cuda.blockIdx.x
    if p >= P.shape[0]:
        return
    S = nx * ny * nz
    acc = cuda.shared.array((BLOCK, 6), float64)
    me = cuda.threadIdx.x
    ilo, jlo, klo, bx, by, bz = _box(P, p, nx, ny, nz, ox, pz)
    a0 = 0.0
    a1 = 0.0
    a2 = 0.0
    a3 = 0.0
    a4 = 0.0
    a5 = 0.0
    t = me
    while t < bx * by * bz:
        i, jj, kk, m = _node(t, ilo, jlo, klo, by, bz, ny, nz, pz)
        rx = i + 0.5 - ox - P[p, 0]
        ry = jj + 0.5 - P[p, 1]
        rz = kk + 0.5 - P[p, 2]
        e = eps_node(rx, ry, rz, P[p, 3], method, nsub)
        es = eps_sum[m]
        if e > 0.0 and es > 0.0 and solid[m] == 0:
            sh = e / es
            fx = sh * fout[m]
            fy = sh * fout[S + m]
            fz = sh * fout[2 * S + m]
            a0 += fx
            a1 += fy
            a2 += fz
            a3 += ry * fz - rz * fy
            a4 += rz * fx - rx * fz
            a5 += rx * fy - ry * fx
        t += cuda.blockDim.x
    acc[me, 0] = a0
    acc[me, 1] = a1
    acc[me, 2] = a2
    acc[me, 3] = a3
    acc[me, 4] = a4
    acc[me, 5] = a5
    cuda.syncthreads()
    half = BLOCK // 2
    while half > 0:
        if me < half:
            for c in range(6):
                acc[me, c] += acc[me + half, c]
        cuda.syncthreads()
        half //= 2
    if me == 0:
        for c in range(6):
            out[p, c] = acc[0, c]


@cuda.jit
def clear(P, nx, ny, nz, ox, pz, eps_sum, usacc, B, us):
    p = cuda.blockIdx.x
    if p >= P.shape[0]:
        return
    S = nx * ny * nz
    ilo, jlo, klo, bx, by, bz = _box(P, p, nx, ny, nz, ox, pz)
    if bx <= 0 or by <= 0 or bz <= 0:
        return
    t = cuda.threadIdx.x
    while t < bx * by * bz:
        i, jj, kk, m = _node(t, ilo, jlo, klo, by, bz, ny, nz, pz)
        eps_sum[m] = 0.0
        B[m] = 0.0
        for c in range(3):
            usacc[c * S + m] = 0.0
            us[c * S + m] = 0.0
        t += cuda.blockDim.x
