"""Hard-case stability suite (docs/design.md §4–§5).

Each case is a public function with its parameters (defaults: the reduced scene stated in its
docstring) returning :class:`Record` (s) of group ``stability``. A case either

* runs its horizon with bounded energy, no NaN, overlap < 5 % of d and fluid mass conserved, or
* is refused before any step with a one-line :class:`~solver.errors.ParameterError` whose
  ``field`` names the offending parameter.

Every record's ``details`` carries ``n_sub`` and ``n_sub_reason`` (the bound that chose it, from
:func:`solver.dem.substep.choose_n_sub` via the scene), the largest overlaps / d, the fluid mass
drift, the energy measures and the wall time.

Coupled trial cases (:func:`_run_monitored`): a :class:`solver.trial.run.Trial` of a reduced
scene whose full health check runs every ``health_every`` = 20 steps and is wrapped to record, at
each check, the relative fluid-mass drift, the largest particle–particle and particle–wall
overlap (``solver.trial.health.max_overlaps``), the fluid kinetic energy ½Σρ|u|² (lattice
units) and the largest particle speed. The horizon is a step count: the case sets the trial's
step limit (``Trial.max_steps``) to it and a stop D̄ far beyond, so a trial that survives its
horizon ends with the trial's own "step limit … reached" diagnosis — here the *expected* end; any
other failure (NaN, Mach, overlap, mass drift, particle leaving upstream) is a real one. The
trial's own checks fail it at overlap > 5 % d and relative mass drift > 1e-6 (f64), so "ran its
horizon" already implies those; the monitored values are reported besides.

Energy bound (coupled cases): the fluid kinetic energy never exceeds 1.5 × its initial value (the
flow starts as the planar Poiseuille profile that the body force sustains; particles and ridges
can only take energy out of it), and no particle moves faster than 2 × the Poiseuille peak
1.5⟨v⟩ (a particle is dragged by the fluid; an integrator instability throws it far faster).
"""
from .monitor import (  # noqa: F401
    FLUID_ENERGY_GROWTH_MAX,
    GROUP,
    OVERLAP_MAX_D,
    PARTICLE_SPEED_MAX,
    REDUCED,
    Record,
    WELL_EDGE_SIGMA,
)
from .trial_cases import (  # noqa: F401
    adhesion_70,
    adhesion_70_substep,
    densest,
    stokes_084,
    tightest,
    trt_tau051,
)
from .dem_cases import (  # noqa: F401
    outlet_contact,
    periodic_y_contact,
)
from .limits import (  # noqa: F401
    injection_nearly_full,
    injection_probe,
    mach_refusal,
)
