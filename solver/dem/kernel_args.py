"""The named argument groups of the jitted DEM kernels (Numba takes namedtuples as arguments and
reads their fields without copying the arrays).

* :class:`Particles` — the particle arrays of a :class:`~solver.dem.state.ParticleState`, under
  the same field names (SI: m, m/s, rad/s, kg, kg m², s, N, N m);
* :class:`Cell` — the test cell: ridge boxes (n, 2, 3) [lo, hi] corners, upper recessed plane
  x_hi, spanwise period h, and the z range z_lo..z_hi of the cell lists (z_hi is the outlet);
* :class:`ContactLaw` — Y*, G* (Pa), β, Coulomb μ of the Hertz/Coulomb law;
* :class:`DLVOLaw` — Hamaker constants A132 (wall) and A131 (pair) in J (0 = that kernel off)
  and the DLVO constants of :class:`solver.dlvo.DLVOConstants`;
* :class:`History` — the tangential-history slots an evaluation writes (partner, ξ, count);
* :class:`Work` — (3,) scratch vectors shared by the per-interaction kernels.

:func:`kernel` compiles a function that allocates nothing (the per-interaction kernels and the
detection and history helpers they use) without Numba's reference-counted runtime (NRT). With
the runtime, every array taken from an argument or a namedtuple field is reference-counted on
entry and exit (atomic updates); per contact that cost about a fifth of a DEM evaluation.
"""
from __future__ import annotations

from collections import namedtuple

from numba import njit

Particles = namedtuple("Particles", "position velocity omega radius mass inertia alive fixed "
                                    "exit_time hist_partner hist_xi force torque")
Cell = namedtuple("Cell", "boxes x_hi h z_lo z_hi")
ContactLaw = namedtuple("ContactLaw", "y_eff g_eff beta mu")
DLVOLaw = namedtuple("DLVOLaw", "a_wall a_pair kappa permittivity psi sigma cutoff ramp")
History = namedtuple("History", "partner xi count")
Work = namedtuple("Work", "xi nv vrel f ft p")


def particles_of(state) -> Particles:
    """The :class:`Particles` view of a :class:`~solver.dem.state.ParticleState` (same arrays)."""
    return Particles(*(getattr(state, k) for k in Particles._fields))



def kernel(fn):
    """``njit(cache=True)`` without the runtime (NRT): for jitted functions that allocate no
    array, so that passing or unpacking arrays costs no reference counting. Such a function may
    raise an exception with a constant message."""
    return njit(cache=True, _nrt=False)(fn)
