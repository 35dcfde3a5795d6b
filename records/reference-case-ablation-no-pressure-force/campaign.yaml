# Reference-case ablation "pressure-gradient force off": the trial gives each particle G V_p along
# the flow (the body force stands for the pressure gradient, which acts on the particle's volume
# too); the paper does not say whether TCLB did. Here it is off, everything else as
# ablation-subgrid.yaml (screening tier, sub-grid walls, exact w/d 1.8), the same seeds.
# ablation-*.yaml, so each comparison is paired trial by trial.
name: reference-case-ablation-no-pressure-force
description: Reference case ablation - pressure-gradient force on particles off (screening, sub-grid walls), phi 0.14
seed: 2019
trials: 4
seeds: point
scene:
  fidelity: screening
  walls: subgrid
  pressure_force: false
grid:
  w_d: 1.8
  G: 8.0e6
  phi: 0.14
