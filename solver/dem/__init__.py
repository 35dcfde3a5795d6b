"""DEM half of the solver (§2.2, docs/design.md §4.3): particle state, Hertz/Coulomb contacts with
tangential history, recessed wall planes and ridge boxes, periodic-y cell lists, velocity-Verlet
sub-stepping with DLVO forces of :mod:`solver.dlvo`. SI units, float64 throughout."""
from .materials import Material, hertz_contact_time  # noqa: F401
from .state import ParticleState, make_state, append_particles, EMPTY, MAX_CONTACTS  # noqa: F401
from .integrate import DEM, DEMParams, Geometry  # noqa: F401
from .substep import choose_n_sub, paper_n_sub  # noqa: F401
