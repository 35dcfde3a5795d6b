"""Verification cases of the coupled LBM–DEM solver (paper §2.3 figures 3, 4, 5 and §3.4
figure 11).

Every case runs the real :class:`solver.coupling.system.CoupledSystem` (PSM fluid + DEM + Coupler);
nothing is replaced by a drag law. The physical scene is the paper's (docs/design.md §3): water
(ρ_f = 1000 kg m⁻³, ν = 1e-6 m² s⁻¹), ρ_p/ρ_f = 3.5, d = 5 µm, ν* = 1/6 (τ = 1, BGK), so
δx = d/N and δt = ν* δx²/ν (N = d/δx, the "resolution"). SI units unless a name ends in ``_lu``.

Hydrodynamic torque: computed by the coupler in every case but **not applied** (paper §2.2,
``apply_torque=False``) unless a case says otherwise; none of the cases here applies it.

Cases (group "coupled"):

1. :func:`figure3a_rebound` — two spheres in a periodic 10d × 5d × 5d box, sphere 1 pushed by a
   constant force switched off just before contact, binary Stokes number St_B = 0.4: the gap must
   not reopen after contact.
2. :func:`figure3b_lubrication` — two spheres approached at constant velocity: F/F_St vs ζ/d
   against Stokes drag + lubrication (2.11) with η_e/d = 0.034, 10 %.
3. :func:`figure4_in_fluid` — figure 4 in a 5d periodic box: equilibrium ζ = 0.66σ ± 0.01σ.
4. :func:`figure5_in_fluid` — figure 5 with a flat channel wall: trapped/escaped against n_sub.
5. :func:`figure11_attachment` — §3.4 critical mean velocity ⟨v⟩* of a particle held on a ridge
   by the wall DLVO force (reduced test-cell section, bisection over the driving gradient).

Quick (``quick=True``) entries are coarse versions that run in seconds; the paper-resolution
versions are registered with ``quick=False``. Each case decides ``passed`` itself against the
tolerance stated in its docstring, and reports its numbers in ``details``.
"""
from ..dem import D, NU, RHO_F, RHO_RATIO, SIGMA, Record  # noqa: F401  (the scene constants)
from .common import (  # noqa: F401
    GROUP,
    PRECISIONS,
    TAU,
    asperity_lever_ratio,
    binary_stokes,
    lubrication_force,
    scene_units,
    stokes_drag,
    v0_from_adhesion,
    wall_shear_drag_coeff,
)
from .figure3 import (  # noqa: F401
    figure3a_fine,
    figure3a_quick,
    figure3a_rebound,
    figure3a_run,
    figure3b_fine,
    figure3b_fine_tclb,
    figure3b_lubrication,
    figure3b_quick,
    single_sphere_drag,
)
from .figure4_5 import (  # noqa: F401
    FIG5_AD,
    FIG5_NSUB,
    figure4_fine,
    figure4_in_fluid,
    figure4_quick,
    figure5_fine,
    figure5_in_fluid,
    figure5_in_fluid_trajectory,
    figure5_quick,
)
from .figure11 import (  # noqa: F401
    AttachmentCell,
    FIG11_D,
    FIG11_HAMAKER,
    FIG11_PAPER_RANGE,
    FIG11_WD,
    critical_velocity,
    figure11_attachment,
    figure11_bracket,
    figure11_fine,
    gradient_to_lu,
)
