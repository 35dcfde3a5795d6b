# Reference-case ablation at φ̄ 0.07, where this solver's rule did not clog by D̄ 200 in 3 of 3
# screening trials (screening-phi0.07.yaml) and the paper's code's sharing rule clogged in 3 of 3:
# at φ̄ 0.14 nearly every trial clogs, so an ablation that raises P cannot show there. The paper says only that particles are added constantly; here they start at rest, not at the local fluid velocity.
# Paired trial by trial with screening-phi0.07.yaml (seed 2019, seeds: point, same grid point).
name: reference-case-ablation-snapped-inject-at-rest-phi0.07
description: Reference case ablation - injected particles start at rest (screening, snapped w/d 1.833), phi 0.07
seed: 2019
trials: 4
seeds: point
scene:
  fidelity: screening
  inject_velocity: rest
grid:
  w_d: 1.8
  G: 8.0e6
  phi: 0.07
