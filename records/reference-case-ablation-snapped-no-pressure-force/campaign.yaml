# Reference-case ablation "pressure-gradient force off" at the screening tier with its snapped
# geometry (halfway bounce-back: w/d 1.833, a/d 0.167, W_r 2 d), paired trial by trial with the
# w/d 1.8 point of width-screening.yaml (the same tier and geometry, seed 2019, seeds: point).
# The sub-grid-wall variants (ablation-subgrid.yaml, ablation-no-pressure-force.yaml) failed
# numerically in their first trials (a local density excursion at the first fluid layer under a
# particle near the wall grows until the Mach check stops the trial; docs/reference-case.md), so
# the modelling ablations run on the snapped geometry, whose trials are stable.
name: reference-case-ablation-snapped-no-pressure-force
description: Reference case ablation - pressure-gradient force on particles off (screening, snapped w/d 1.833), phi 0.14
seed: 2019
trials: 4
seeds: point
scene:
  fidelity: screening
  pressure_force: false
grid:
  w_d: 1.8
  G: 8.0e6
  phi: 0.14
