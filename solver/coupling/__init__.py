"""The LBM↔DEM exchange (partially saturated method).

- :mod:`.units`    SI ↔ lattice-unit conversions (δx, δt, ρ_f).
- :mod:`.mapping`  particles → nodes (PSM solid fraction ε, weight B, solid velocity u_s) and the
                   per-node momentum exchange → per-particle hydrodynamic force and torque.
- :mod:`.system`   :class:`CoupledSystem`: Fluid (PSM) + DEM + the exchange, one LBM step at a time.
- :mod:`.bench`    step-cost breakdown of the coupled step against the bare LBM.

The trial built on it (injection, progress, health, checkpoints, the step loop) is
:mod:`solver.trial`.
"""
