"""The generator's fused AA stream–collide kernels (even and odd step, line runs, PSM paths, the
ghost copy) composed of the CPU backend's per-node functions. Driven by
:mod:`solver.lbm._codegen`."""
from __future__ import annotations

import re

from solver.lbm.lattice import C, OPP, Q
from solver.lbm._codegen_node import FS, HEADER, UNROLL, _tuple


def _blocked(ind, load_expr, store_expr):
    """Unrolled block of UNROLL consecutive k: all loads, then UNROLL node updates, then stores.

    load_expr(i, u) / store_expr(i, u) give the array access for population i, lane u. Loads
    before stores lets LLVM's SLP vectoriser pack the lanes without alias checks.
    """
    out = []
    for u in range(UNROLL):
        for i in range(Q):
            out.append(f"{ind}f{i}_{u} = {load_expr(i, u)}")
    for u in range(UNROLL):
        tup = "(" + ", ".join(f"f{i}_{u}" for i in range(Q)) + ",)"
        out.append(f"{ind}p_{u} = node_fluid({tup}, Fx, Fy, Fz, omega_plus, omega_minus, weight_shift)")
    for i in range(Q):
        for u in range(UNROLL):
            out.append(f"{ind}{store_expr(i, u)} = p_{u}[{i}]")
    return "\n".join(out)


def _psm_call(ind, tup, kx, lane=""):
    """Lines computing p{lane} at node (x, y, kx): PSM update where B > 0, else pure fluid."""
    return "\n".join([
        f"{ind}b{lane} = B[x, y, {kx}]",
        f"{ind}if b{lane} > 0.0:",
        f"{ind}    p{lane}, gx, gy, gz = node_psm({tup}, Fx, Fy, Fz, omega_plus, omega_minus, b{lane}, "
        f"us[0, x, y, {kx}], us[1, x, y, {kx}], us[2, x, y, {kx}], superpose, weight_shift)",
        f"{ind}    fout[0, x, y, {kx}] = gx",
        f"{ind}    fout[1, x, y, {kx}] = gy",
        f"{ind}    fout[2, x, y, {kx}] = gz",
        f"{ind}else:",
        f"{ind}    p{lane} = node_fluid({tup}, Fx, Fy, Fz, omega_plus, omega_minus, weight_shift)",
    ])


def _psm_uncond(ind, tup, kx):
    """Lines computing p at a node known to have B > 0 (PSM run): no branch, vectorisable."""
    return "\n".join([
        f"{ind}p, gx, gy, gz = node_psm({tup}, Fx, Fy, Fz, omega_plus, omega_minus, B[x, y, {kx}], "
        f"us[0, x, y, {kx}], us[1, x, y, {kx}], us[2, x, y, {kx}], superpose, weight_shift)",
        f"{ind}fout[0, x, y, {kx}] = gx",
        f"{ind}fout[1, x, y, {kx}] = gy",
        f"{ind}fout[2, x, y, {kx}] = gz",
    ])


def _blocked_psm(ind, load_expr, store_expr, kexpr):
    """As :func:`_blocked` for a PSM line: a block with no B > 0 node takes the pure-fluid lanes
    (vectorised); a block with one does the per-lane PSM test (B = 0 lanes stay pure fluid)."""
    out = []
    for u in range(UNROLL):
        for i in range(Q):
            out.append(f"{ind}f{i}_{u} = {load_expr(i, u)}")
    cond = " + ".join(f"B[x, y, {kexpr(u)}]" for u in range(UNROLL))
    out.append(f"{ind}if {cond} > 0.0:")
    for u in range(UNROLL):
        tup = "(" + ", ".join(f"f{i}_{u}" for i in range(Q)) + ",)"
        out.append(_psm_call(ind + "    ", tup, kexpr(u), f"_{u}"))
    out.append(f"{ind}else:")
    for u in range(UNROLL):
        tup = "(" + ", ".join(f"f{i}_{u}" for i in range(Q)) + ",)"
        out.append(f"{ind}    p_{u} = node_fluid({tup}, Fx, Fy, Fz, omega_plus, omega_minus, weight_shift)")
    for i in range(Q):
        for u in range(UNROLL):
            out.append(f"{ind}{store_expr(i, u)} = p_{u}[{i}]")
    return "\n".join(out)


#: the solid operators with their own generated kernel module: {name: (module, node function)}
OPERATOR_KERNELS = {"nebb": ("kernels.py", "psm_trt_guo_post"),
                    "sc3": ("kernels_sc3.py", "psm_sc3_trt_guo_post")}


def gen_kernels(operator: str = "nebb"):
    """The kernel module's source for the solid ``operator`` of :data:`OPERATOR_KERNELS`:
    "nebb" (``kernels.py``: NEBB, or superposition by the kernels' ``superpose`` argument) or
    "sc3" (``kernels_sc3.py``: the same kernels with the SC3 PSM node; ``superpose`` ignored)."""
    src = _gen_kernels()
    if operator == "nebb":
        return src
    if operator != "sc3":
        raise ValueError(f"operator must be one of {', '.join(OPERATOR_KERNELS)}, got {operator!r}")
    edits = [
        ("from solver.lbm.cpu import moments, trt_guo_post, psm_trt_guo_post",
         "from solver.lbm.cpu import moments, trt_guo_post, psm_sc3_trt_guo_post"),
        ('"""Fused stream–collide kernels (AA pattern, in place) for D3Q19 with Guo forcing and PSM.\n',
         '"""Fused stream–collide kernels (AA pattern, in place) for D3Q19 with Guo forcing and PSM,\n'
         'the PSM node with the SC3 solid operator (:func:`solver.lbm.psm_node.psm_sc3`; the\n'
         'kernels\' ``superpose`` argument is ignored). Otherwise the kernels of :mod:`solver.lbm.kernels`.\n'),
        ("    k_superpose = one if superpose else one - one\n"
         "    return psm_trt_guo_post(f, rs, rho, ux, uy, uz, Fx, Fy, Fz, omega_plus, omega_minus, b, usx, usy, usz, k_superpose)",
         "    return psm_sc3_trt_guo_post(f, rs, rho, ux, uy, uz, Fx, Fy, Fz, omega_plus, omega_minus, b, usx, usy, usz)"),
    ]
    for a, b in edits:
        assert src.count(a) == 1, a
        src = src.replace(a, b)
    return src


def _gen_kernels():
    L = []
    add = L.append
    add(HEADER + '''"""Fused stream–collide kernels (AA pattern, in place) for D3Q19 with Guo forcing and PSM.

Storage: one 3-D array (nx, ny, nz) per population, passed as 19 separate arguments A0..A18
(separate array arguments of a parfor are marked noalias, which lets LLVM vectorise), z innermost. Populations are stored as f_i − weight_shift·w_i (``weight_shift = 1`` for float32, 0 for float64).

AA pattern (Bailey et al. 2009, ICPP; Wittmann et al. 2013, Comput. Math. Appl. 65, 1046):
* even step: at node n read f_i = A_i[n], collide, write f*_i to A_ī[n] (purely local);
* odd step: read f_i = A_ī[n − c_i], collide, write f*_i to A_i[n + c_i].
After an odd step the arrays hold the streamed (pre-collision) populations in natural order.
Halfway bounce-back on wall solid nodes through ghost cells (odd step only; the even step is
local): for every wall link (fluid n, solid s = n − c_i) :func:`ghost_copy` sets A_ī[s] = A_i[n]
(= f*_ī(n) of the even step) before the odd step and A_i[n] = A_ī[s] after it. The odd update then
streams unconditionally — n reads f_i = A_ī[n − c_i] = A_ī[s] and writes f*_ī to A_ī[n − c_i] — so
lines next to walls take the same branch-free vectorised path as bulk lines. Every node reads and
writes the same set of memory cells, so the update is in place and race-free under ``prange``
over (x, y) lines. Periodic in x, y, z (walls are solid nodes; their populations hold only ghost
copies, never read as fluid).

Line flags (per (x, y) line, ``flags[x*ny + y]``; the bits of :mod:`solver.lbm.flags`): WALL =
a wall solid node in the line, NEAR_WALL = a wall solid node in the line or one of its 8
neighbour lines (informational), PSM = a PSM node (B > 0) in the line, ALL_SOLID = every node of
the line is wall solid (skipped). ``runs[line, r] = (k0, k1, kind)`` split a line with WALL or
PSM into ``nruns[line]`` runs of pure-fluid (kind 0) and B > 0
(kind 1) nodes, wall solid nodes left out, each a branch-free loop (``nruns = -1``: too many
runs, per-node tests instead). Lines with neither flag take the branch-free path over the whole
line. Wall solid nodes do no work (``skipw`` true; with ``skipw`` false, for timing the saving,
lines without PSM nodes are updated whole, wall nodes included: their writes land only in ghost
cells or in cells the ghost copy overwrites, so the fluid result is the same); nodes with B = 0
do not pay for the PSM.

PSM seam: ``B`` (nx, ny, nz) weighting, ``us`` (3, nx, ny, nz) solid velocity, ``fout``
(3, nx, ny, nz) receives −B Σ Ω^s_i c_i at every node with B > 0 and 0 at the B = 0 nodes a PSM
run was padded with (others are left as they were: read ``fout`` only where B > 0). PSM lines whose runs overflow ``runs`` take a path with a
per-node B test (per UNROLL-node block). Lattice units.

What keeps the z loops vectorised (each measured, see the generator): ``error_model='numpy'``
(no ZeroDivisionError exit on 1/ρ), node results unpacked into floats (no tuple variable in the
prange body, which would drop noalias), run loops counted from 0 (k ≥ 0 provable, no negative-index
wraparound), constants typed after the populations (float32 stays float32).
"""
import numpy as np
from numba import njit, prange

from solver.lbm._typed import consts, like
from solver.lbm.cpu import moments, trt_guo_post, psm_trt_guo_post
from solver.lbm.flags import WALL, PSM, ALL_SOLID

UNROLL = %d


@njit(cache=True)
def node_fluid(f, Fx, Fy, Fz, omega_plus, omega_minus, weight_shift):
    """Post-collision 19-tuple f* = f + Ω(f) + S at a pure fluid node (TRT/BGK + Guo).

    f in the shifted storage f_i − weight_shift·w_i; the result in the same storage and float type.
    """
    one, half, c15, c3, c45, c9, W0, W1, W2 = consts(f[0])
    rs, jx, jy, jz = moments(f)
    rho = rs + weight_shift
    inv = one / rho
    ux = (jx + half * Fx) * inv
    uy = (jy + half * Fy) * inv
    uz = (jz + half * Fz) * inv
    return trt_guo_post(f, rs, rho, ux, uy, uz, Fx, Fy, Fz, omega_plus, omega_minus)


@njit(cache=True)
def node_psm(f, Fx, Fy, Fz, omega_plus, omega_minus, b, usx, usy, usz, superpose, weight_shift):
    """PSM node: f* = f + (1 − B)[Ω + S] + B Ω^s; returns the flat 22-tuple (f*_0..f*_18, force on
    the solid −B Σ Ω^s c) (flat: a tuple-valued variable in a parfor body defeats noalias).

    f in the shifted storage f_i − weight_shift·w_i; B and u_s (float64 fields) are cast to its type.
    """
    one, half, c15, c3, c45, c9, W0, W1, W2 = consts(f[0])
    b = like(f[0], b)
    usx = like(f[0], usx)
    usy = like(f[0], usy)
    usz = like(f[0], usz)
    rs, jx, jy, jz = moments(f)
    rho = rs + weight_shift
    inv = one / rho
    ux = (jx + half * Fx) * inv
    uy = (jy + half * Fy) * inv
    uz = (jz + half * Fz) * inv
    k_superpose = one if superpose else one - one
    return psm_trt_guo_post(f, rs, rho, ux, uy, uz, Fx, Fy, Fz, omega_plus, omega_minus, b, usx, usy, usz, k_superpose)
''')
    # ---------------- even step
    views_own = "\n".join(f"        a{i} = A{i}[x, y]" for i in range(Q))
    load_own = "\n".join(f"            f{i} = a{i}[k]" for i in range(Q))
    ftuple = _tuple(FS)
    store_swap = "\n".join(f"            a{OPP[i]}[k] = p[{i}]" for i in range(Q))
    add('''

@njit(cache=True, parallel=True)
def aa_even(''' + ', '.join(f'A{i}' for i in range(Q)) + ''', solid, flags, runs, nruns, B, us, fout, omega_plus, omega_minus, Fx, Fy, Fz, weight_shift, superpose, skipw):
    """Even AA step (local collide, write swapped slots) over the whole lattice, in place."""
    nx, ny, nz = solid.shape
    for line in prange(nx * ny):
        x = line // ny
        y = line - x * ny
        fl = flags[line]
        if not skipw:   # wall nodes computed like fluid (their results only reach ghost cells)
            fl = fl & ~(WALL | ALL_SOLID)
        if fl & ALL_SOLID:
            continue
''' + views_own + '''
        if (fl & (WALL | PSM)) == 0:
            nb = nz - nz % UNROLL
            for kb in range(0, nb, UNROLL):
''' + _blocked("                ", lambda i, u: f"a{i}[kb + {u}]", lambda i, u: f"a{OPP[i]}[kb + {u}]") + '''
            for k in range(nb, nz):
''' + load_own.replace("            f", "                f") + '''
                p = node_fluid(''' + ftuple + ''', Fx, Fy, Fz, omega_plus, omega_minus, weight_shift)
''' + store_swap.replace("            a", "                a") + '''
        elif nruns[line] >= 0:
            for r in range(nruns[line]):
                k0 = max(runs[line, r, 0], 0)
                k1 = runs[line, r, 1]
                if runs[line, r, 2] == 0:
                    for j in range(k1 - k0):
                        k = k0 + j
''' + load_own.replace("            f", "                        f") + '''
                        p = node_fluid(''' + ftuple + ''', Fx, Fy, Fz, omega_plus, omega_minus, weight_shift)
''' + store_swap.replace("            a", "                        a") + '''
                else:
                    for j in range(k1 - k0):
                        k = k0 + j
''' + load_own.replace("            f", "                        f") + '''
''' + _psm_uncond("                        ", ftuple, "k") + '''
''' + store_swap.replace("            a", "                        a") + '''
        elif (fl & WALL) == 0:
            nb = nz - nz % UNROLL
            for kb in range(0, nb, UNROLL):
''' + _blocked_psm("                ", lambda i, u: f"a{i}[kb + {u}]", lambda i, u: f"a{OPP[i]}[kb + {u}]", lambda u: f"kb + {u}") + '''
            for k in range(nb, nz):
''' + load_own.replace("            f", "                f") + '''
''' + _psm_call("                ", ftuple, "k") + '''
''' + store_swap.replace("            a", "                a") + '''
        else:
            for k in range(nz):
                if solid[x, y, k]:
                    continue
''' + load_own.replace("            f", "                f") + '''
                b = B[x, y, k]
                if b > 0.0:
                    p, gx, gy, gz = node_psm(''' + ftuple + ''', Fx, Fy, Fz, omega_plus, omega_minus, b,
                                             us[0, x, y, k], us[1, x, y, k], us[2, x, y, k],
                                             superpose, weight_shift)
                    fout[0, x, y, k] = gx
                    fout[1, x, y, k] = gy
                    fout[2, x, y, k] = gz
                else:
                    p = node_fluid(''' + ftuple + ''', Fx, Fy, Fz, omega_plus, omega_minus, weight_shift)
''' + store_swap.replace("            a", "                a") + '''
''')
    # ---------------- odd step
    # source line for population i: (x - cx, y - cy), slot OPP[i]; dest line (x + cx, y + cy) slot i
    def xyname(c, a):
        if a == 0:
            return {0: "x", 1: "xp", -1: "xm"}[c]
        return {0: "y", 1: "yp", -1: "ym"}[c]
    src_views = "\n".join(
        f"        s{i} = A{OPP[i]}[{xyname(-C[i][0], 0)}, {xyname(-C[i][1], 1)}]" for i in range(Q))
    dst_views = "\n".join(
        f"        d{i} = A{i}[{xyname(C[i][0], 0)}, {xyname(C[i][1], 1)}]" for i in range(Q))

    def kidx(c, km, kp):
        return {0: "k", 1: kp, -1: km}[c]

    def fast_body(ind, km, kp):
        lo = "\n".join(f"{ind}f{i} = s{i}[{kidx(-C[i][2], km, kp)}]" for i in range(Q))
        st = "\n".join(f"{ind}d{i}[{kidx(C[i][2], km, kp)}] = p[{i}]" for i in range(Q))
        return lo + f"\n{ind}p = node_fluid({ftuple}, Fx, Fy, Fz, omega_plus, omega_minus, weight_shift)\n" + st

    def fast_body_psm(ind, km, kp):
        lo = "\n".join(f"{ind}f{i} = s{i}[{kidx(-C[i][2], km, kp)}]" for i in range(Q))
        st = "\n".join(f"{ind}d{i}[{kidx(C[i][2], km, kp)}] = p[{i}]" for i in range(Q))
        return lo + "\n" + _psm_call(ind, ftuple, "k") + "\n" + st

    def fast_body_uncond(ind, km, kp):
        lo = "\n".join(f"{ind}f{i} = s{i}[{kidx(-C[i][2], km, kp)}]" for i in range(Q))
        st = "\n".join(f"{ind}d{i}[{kidx(C[i][2], km, kp)}] = p[{i}]" for i in range(Q))
        return lo + "\n" + _psm_uncond(ind, ftuple, "k") + "\n" + st

    def gen_body(ind):
        """Per-node odd update (solid and B tested per node); streaming is unconditional: the
        wall links read and write ghost cells in the solid nodes (see module docstring)."""
        out = []
        for i in range(Q):
            sx, sy, sz = (xyname(-C[i][0], 0), xyname(-C[i][1], 1), kidx(-C[i][2], "km", "kp"))
            out.append(f"{ind}f{i} = A{OPP[i]}[{sx}, {sy}, {sz}]")
        out.append(f"{ind}b = B[x, y, k]")
        out.append(f"{ind}if b > 0.0:")
        out.append(f"{ind}    p, gx, gy, gz = node_psm({ftuple}, Fx, Fy, Fz, omega_plus, omega_minus, b, "
                   f"us[0, x, y, k], us[1, x, y, k], us[2, x, y, k], superpose, weight_shift)")
        out.append(f"{ind}    fout[0, x, y, k] = gx")
        out.append(f"{ind}    fout[1, x, y, k] = gy")
        out.append(f"{ind}    fout[2, x, y, k] = gz")
        out.append(f"{ind}else:")
        out.append(f"{ind}    p = node_fluid({ftuple}, Fx, Fy, Fz, omega_plus, omega_minus, weight_shift)")
        for i in range(Q):
            dx, dy, dz = (xyname(C[i][0], 0), xyname(C[i][1], 1), kidx(C[i][2], "km", "kp"))
            out.append(f"{ind}A{i}[{dx}, {dy}, {dz}] = p[{i}]")
        return "\n".join(out)

    add('''

@njit(cache=True, parallel=True)
def aa_odd(''' + ', '.join(f'A{i}' for i in range(Q)) + ''', solid, flags, runs, nruns, B, us, fout, omega_plus, omega_minus, Fx, Fy, Fz, weight_shift, superpose, skipw):
    """Odd AA step (gather from neighbours, scatter to neighbours) over the lattice, in place."""
    nx, ny, nz = solid.shape
    for line in prange(nx * ny):
        x = line // ny
        y = line - x * ny
        fl = flags[line]
        if not skipw:   # wall nodes computed like fluid (their results only reach ghost cells)
            fl = fl & ~(WALL | ALL_SOLID)
        if fl & ALL_SOLID:
            continue
        xm = x - 1 if x > 0 else nx - 1
        xp = x + 1 if x < nx - 1 else 0
        ym = y - 1 if y > 0 else ny - 1
        yp = y + 1 if y < ny - 1 else 0
        if (fl & (WALL | PSM)) == 0:
''' + src_views.replace("        s", "            s") + "\n" + dst_views.replace("        d", "            d") + '''
            # k = 0 (periodic wrap peeled)
            k = 0
''' + fast_body("            ", "nz - 1", "1") + '''
            nb = 1 + ((nz - 2) // UNROLL) * UNROLL
            for kb in range(1, nb, UNROLL):
''' + _blocked("                ", lambda i, u: f"s{i}[kb + {u - C[i][2]}]", lambda i, u: f"d{i}[kb + {u + C[i][2]}]") + '''
            for k in range(nb, nz - 1):
''' + fast_body("                ", "k - 1", "k + 1") + '''
            k = nz - 1
''' + fast_body("            ", "k - 1", "0") + '''
        elif nruns[line] >= 0:
''' + src_views.replace("        s", "            s") + "\n" + dst_views.replace("        d", "            d") + '''
            k = 0
            if solid[x, y, 0] == 0:
''' + fast_body_psm("                ", "nz - 1", "1") + '''
            for r in range(nruns[line]):
                k0 = max(runs[line, r, 0], 1)
                k1 = min(runs[line, r, 1], nz - 1)
                if runs[line, r, 2] == 0:
                    for j in range(k1 - k0):
                        k = k0 + j
''' + fast_body("                        ", "k - 1", "k + 1") + '''
                else:
                    for j in range(k1 - k0):
                        k = k0 + j
''' + fast_body_uncond("                        ", "k - 1", "k + 1") + '''
            k = nz - 1
            if solid[x, y, nz - 1] == 0:
''' + fast_body_psm("                ", "k - 1", "0") + '''
        elif (fl & WALL) == 0:
''' + src_views.replace("        s", "            s") + "\n" + dst_views.replace("        d", "            d") + '''
            k = 0
''' + fast_body_psm("            ", "nz - 1", "1") + '''
            nb = 1 + ((nz - 2) // UNROLL) * UNROLL
            for kb in range(1, nb, UNROLL):
''' + _blocked_psm("                ", lambda i, u: f"s{i}[kb + {u - C[i][2]}]", lambda i, u: f"d{i}[kb + {u + C[i][2]}]", lambda u: f"kb + {u}") + '''
            for k in range(nb, nz - 1):
''' + fast_body_psm("                ", "k - 1", "k + 1") + '''
            k = nz - 1
''' + fast_body_psm("            ", "k - 1", "0") + '''
        else:
            for k in range(nz):
                if solid[x, y, k]:
                    continue
                km = k - 1 if k > 0 else nz - 1
                kp = k + 1 if k < nz - 1 else 0
''' + gen_body("                ") + '''
''')
    add('''

@njit(cache=True, parallel=True)
def ghost_copy(buf, dst, src):
    """buf[dst[j]] = buf[src[j]] for every wall link j (flat indices into the population buffer);
    dst and src are disjoint sets, so the copies are independent."""
    for j in prange(dst.shape[0]):
        buf[dst[j]] = buf[src[j]]
''')
    return _scalarise_tuples(_inline_views("".join(L).replace("UNROLL = %d", f"UNROLL = {UNROLL}")))


# Run loops are written ``for j in range(k1 - k0): k = k0 + j`` with k0 = max(·, 0 or 1): with
# ``range(k0, k1)`` LLVM cannot prove k ≥ 0, Numba's negative-index wraparound select stays in every
# access and the loop does not vectorise (measured: scalar code; this form: packed ymm).


def _scalarise_tuples(src):
    """Unpack the node functions' results into 19 (22) float variables, never a tuple variable.

    Numba's parfor alias analysis treats any tuple-valued variable that is copied (the SSA merge
    of ``p`` assigned in two branches, or ``p, gx, gy, gz = ...``) as a potential array alias; one
    alias anywhere in the prange body drops the ``noalias`` flag of the whole gufunc, and LLVM then
    needs 19 x 19 runtime pointer checks and gives up vectorising ("too many memory checks").
    Floats are immutable to that analysis, so unpacking straight into floats keeps noalias.
    """
    import re
    qs = lambda lane: ", ".join(f"q{i}{lane}" for i in range(Q))
    src = re.sub(r"^(\s*)p(_\d+)? = node_fluid\(",
                 lambda m: f"{m.group(1)}{qs(m.group(2) or '')} = node_fluid(", src, flags=re.M)
    src = re.sub(r"^(\s*)p(_\d+)?, gx, gy, gz = node_psm\(",
                 lambda m: f"{m.group(1)}{qs(m.group(2) or '')}, gx, gy, gz = node_psm(", src,
                 flags=re.M)
    src = re.sub(r"\bp(_\d+)?\[(\d+)\]", lambda m: f"q{m.group(2)}{m.group(1) or ''}", src)
    assert not re.search(r"\bp(_\d+)?\b", src.split("def aa_even")[1]), "tuple variable left"
    return src


def _inline_views(src):
    """Replace the per-line 1-D views (a_i = A_i[x, y] ...) by direct 3-D indexing.

    Creating a view inside the prange body costs two atomic reference-count updates each, 38 per
    line; direct A[x, y, k] indexing is affine in k and vectorises the same.
    """
    import re
    view = re.compile(r"^(\s*)([asd]\d+) = (A\d+)\[(\w+), (\w+)\]\n", re.M)
    out_lines = []
    table = {}
    for line in src.splitlines(keepends=True):
        m = view.match(line)
        if m:
            table[m.group(2)] = f"{m.group(3)}[{m.group(4)}, {m.group(5)}, "
            continue
        if table:
            line = re.sub(r"\b([asd]\d+)\[", lambda mm: table.get(mm.group(1), mm.group(1) + "[")
                          if mm.group(1) in table else mm.group(0), line)
        out_lines.append(line)
    return "".join(out_lines)
