"""Fused stream–collide kernels of the CUDA backend (AA pattern, in place): the layout of
:mod:`solver.lbm.kernels` on a device, one thread per node, composed of the device-compiled
per-node functions of :mod:`solver.lbm.cuda_node` (the physics is not repeated here).

Storage: structure of arrays, one flat buffer ``A`` of 19 × S values (S = nx·ny·nz), population
i of node n at ``A[i*S + n]``, n = (x·ny + y)·nz + z. Consecutive threads take consecutive n,
i.e. consecutive z (the streamwise axis, the longest of the test cell), so every population's
loads and stores of a warp are coalesced. float64 stores f_i, float32 f_i − w_i (as on the CPU).

* even step: read f_i = A_i[n], collide, write f*_i to A_ī[n];
* odd step: read f_i = A_ī[n − c_i], collide, write f*_i to A_i[n + c_i] (periodic wrap);
  halfway bounce-back through the same ghost-cell links as the CPU (:func:`ghost_copy` before and
  after the odd step, indices from :func:`solver.lbm.fluid.wall_links` with stride S).

Wall solid nodes return at once. A node with B > 0 takes the PSM update and writes the force
density on the solid, −B Σ Ω^s_i c_i, to ``fout[c*S + n]``; other nodes the fluid update. The PSM
fields are float64 (B, us, fout: flat S and 3·S) as on the CPU. Lattice units.
"""
from numba import cuda

from solver.lbm.cuda_node import node_fluid, node_psm


@cuda.jit
def aa_even(A, nx, ny, nz, solid, B, us, fout, omega_plus, omega_minus, Fx, Fy, Fz, weight_shift, superpose):
    """Even AA step at every node (local: read A_i[n], write A_ī[n])."""
    S = nx * ny * nz
    n = cuda.grid(1)
    if n >= S or solid[n] != 0:
        return
    f0 = A[0 * S + n]
    f1 = A[1 * S + n]
    f2 = A[2 * S + n]
    f3 = A[3 * S + n]
    f4 = A[4 * S + n]
    f5 = A[5 * S + n]
    f6 = A[6 * S + n]
    f7 = A[7 * S + n]
    f8 = A[8 * S + n]
    f9 = A[9 * S + n]
    f10 = A[10 * S + n]
    f11 = A[11 * S + n]
    f12 = A[12 * S + n]
    f13 = A[13 * S + n]
    f14 = A[14 * S + n]
    f15 = A[15 * S + n]
    f16 = A[16 * S + n]
    f17 = A[17 * S + n]
    f18 = A[18 * S + n]
    b = B[n]
    if b > 0.0:
        q0, q1, q2, q3, q4, q5, q6, q7, q8, q9, q10, q11, q12, q13, q14, q15, q16, q17, q18, gx, gy, gz = node_psm((f0, f1, f2, f3, f4, f5, f6, f7, f8, f9, f10, f11, f12, f13, f14, f15, f16, f17, f18,), Fx, Fy, Fz, omega_plus, omega_minus, b, us[n], us[S + n], us[2 * S + n], superpose, weight_shift)
        fout[n] = gx
        fout[S + n] = gy
        fout[2 * S + n] = gz
    else:
        q0, q1, q2, q3, q4, q5, q6, q7, q8, q9, q10, q11, q12, q13, q14, q15, q16, q17, q18 = node_fluid((f0, f1, f2, f3, f4, f5, f6, f7, f8, f9, f10, f11, f12, f13, f14, f15, f16, f17, f18,), Fx, Fy, Fz, omega_plus, omega_minus, weight_shift)
    A[0 * S + n] = q0
    A[2 * S + n] = q1
    A[1 * S + n] = q2
    A[4 * S + n] = q3
    A[3 * S + n] = q4
    A[6 * S + n] = q5
    A[5 * S + n] = q6
    A[8 * S + n] = q7
    A[7 * S + n] = q8
    A[10 * S + n] = q9
    A[9 * S + n] = q10
    A[12 * S + n] = q11
    A[11 * S + n] = q12
    A[14 * S + n] = q13
    A[13 * S + n] = q14
    A[16 * S + n] = q15
    A[15 * S + n] = q16
    A[18 * S + n] = q17
    A[17 * S + n] = q18


@cuda.jit
def aa_odd(A, nx, ny, nz, solid, B, us, fout, omega_plus, omega_minus, Fx, Fy, Fz, weight_shift, superpose):
    """Odd AA step at every node (read A_ī[n − c_i], write A_i[n + c_i], periodic)."""
    S = nx * ny * nz
    n = cuda.grid(1)
    if n >= S or solid[n] != 0:
        return
    x = n // (ny * nz)
    y = (n // nz) % ny
    z = n % nz
    xm = x - 1 if x > 0 else nx - 1
    xp = x + 1 if x < nx - 1 else 0
    ym = y - 1 if y > 0 else ny - 1
    yp = y + 1 if y < ny - 1 else 0
    zm = z - 1 if z > 0 else nz - 1
    zp = z + 1 if z < nz - 1 else 0
    f0 = A[0 * S + ((x * ny + y) * nz + z)]
    f1 = A[2 * S + ((xm * ny + y) * nz + z)]
    f2 = A[1 * S + ((xp * ny + y) * nz + z)]
    f3 = A[4 * S + ((x * ny + ym) * nz + z)]
    f4 = A[3 * S + ((x * ny + yp) * nz + z)]
    f5 = A[6 * S + ((x * ny + y) * nz + zm)]
    f6 = A[5 * S + ((x * ny + y) * nz + zp)]
    f7 = A[8 * S + ((xm * ny + ym) * nz + z)]
    f8 = A[7 * S + ((xp * ny + yp) * nz + z)]
    f9 = A[10 * S + ((xm * ny + yp) * nz + z)]
    f10 = A[9 * S + ((xp * ny + ym) * nz + z)]
    f11 = A[12 * S + ((xm * ny + y) * nz + zm)]
    f12 = A[11 * S + ((xp * ny + y) * nz + zp)]
    f13 = A[14 * S + ((xm * ny + y) * nz + zp)]
    f14 = A[13 * S + ((xp * ny + y) * nz + zm)]
    f15 = A[16 * S + ((x * ny + ym) * nz + zm)]
    f16 = A[15 * S + ((x * ny + yp) * nz + zp)]
    f17 = A[18 * S + ((x * ny + ym) * nz + zp)]
    f18 = A[17 * S + ((x * ny + yp) * nz + zm)]
    b = B[n]
    if b > 0.0:
        q0, q1, q2, q3, q4, q5, q6, q7, q8, q9, q10, q11, q12, q13, q14, q15, q16, q17, q18, gx, gy, gz = node_psm((f0, f1, f2, f3, f4, f5, f6, f7, f8, f9, f10, f11, f12, f13, f14, f15, f16, f17, f18,), Fx, Fy, Fz, omega_plus, omega_minus, b, us[n], us[S + n], us[2 * S + n], superpose, weight_shift)
        fout[n] = gx
        fout[S + n] = gy
        fout[2 * S + n] = gz
    else:
        q0, q1, q2, q3, q4, q5, q6, q7, q8, q9, q10, q11, q12, q13, q14, q15, q16, q17, q18 = node_fluid((f0, f1, f2, f3, f4, f5, f6, f7, f8, f9, f10, f11, f12, f13, f14, f15, f16, f17, f18,), Fx, Fy, Fz, omega_plus, omega_minus, weight_shift)
    A[0 * S + ((x * ny + y) * nz + z)] = q0
    A[1 * S + ((xp * ny + y) * nz + z)] = q1
    A[2 * S + ((xm * ny + y) * nz + z)] = q2
    A[3 * S + ((x * ny + yp) * nz + z)] = q3
    A[4 * S + ((x * ny + ym) * nz + z)] = q4
    A[5 * S + ((x * ny + y) * nz + zp)] = q5
    A[6 * S + ((x * ny + y) * nz + zm)] = q6
    A[7 * S + ((xp * ny + yp) * nz + z)] = q7
    A[8 * S + ((xm * ny + ym) * nz + z)] = q8
    A[9 * S + ((xp * ny + ym) * nz + z)] = q9
    A[10 * S + ((xm * ny + yp) * nz + z)] = q10
    A[11 * S + ((xp * ny + y) * nz + zp)] = q11
    A[12 * S + ((xm * ny + y) * nz + zm)] = q12
    A[13 * S + ((xp * ny + y) * nz + zm)] = q13
    A[14 * S + ((xm * ny + y) * nz + zp)] = q14
    A[15 * S + ((x * ny + yp) * nz + zp)] = q15
    A[16 * S + ((x * ny + ym) * nz + zm)] = q16
    A[17 * S + ((x * ny + yp) * nz + zm)] = q17
    A[18 * S + ((x * ny + ym) * nz + zp)] = q18


@cuda.jit
def ghost_copy(A, dst, src):
    """A[dst[j]] = A[src[j]] for every wall link j (disjoint sets: independent copies)."""
    j = cuda.grid(1)
    if j < dst.shape[0]:
        A[dst[j]] = A[src[j]]


@cuda.jit
def copy(dst, src):
    """dst[j] = src[j] (the device's own streaming bandwidth: one read and one write per value)."""
    j = cuda.grid(1)
    if j < dst.shape[0]:
        dst[j] = src[j]
