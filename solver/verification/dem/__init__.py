"""Verification cases of the DEM and DLVO half: table 1, figure 4, restitution and Hertz
contact time, Coulomb friction, figure 5 (n_sub), cell lists vs brute force, hard cases.

Stand-alone: no LBM. Where a case needs the fluid's damping it uses the Stokes drag
F = −3πρ_f ν d v of the paper's water scene as a stand-in (said in each docstring). SI units.
"""
from .common import (  # noqa: F401
    D,
    NU,
    RHO_F,
    RHO_RATIO,
    Record,
    SIGMA,
    lbm_dt,
    stokes_coeff,
)
from .dlvo_cases import (  # noqa: F401
    TABLE1,
    equilibrium_zeta,
    figure4_equilibrium,
    table1_adhesion,
)
from .contact_cases import (  # noqa: F401
    contact_duration,
    coulomb,
    head_on,
    oblique_impact,
    pressed_sphere,
    restitution,
)
from .figure5_nsub import (  # noqa: F401
    FIG5_AD,
    FIG5_NSUB,
    FIG5_PAPER,
    barrier_zeta,
    figure5,
    figure5_trajectory,
)
from .cells import (  # noqa: F401
    cells_vs_brute,
    random_packing,
)
from .hard import (  # noqa: F401
    HARD_HAMAKER,
    hard_case_run,
    hard_cases,
)
