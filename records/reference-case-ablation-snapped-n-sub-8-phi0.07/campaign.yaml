# Reference-case ablation of the DEM sub-stepping at φ̄ 0.07, where this solver's rule did not clog
# by D̄ 200 in 3 of 3 screening trials (screening-phi0.07.yaml). n_sub here is the largest of its
# bounds (solver.dem.substep): in this mechanical scene the contact bound, 20 DEM steps per Hertz
# contact, gives n_sub 2 at the screening tier (1 at the paper tier). The paper's §2.3 rule
# ("a maximum n_sub = 8 is employed for Ad_w ≲ 9") read literally gives 8 for Ad_w = 0; the
# project applies it only where the wall is electrostatic (docs/design.md §4.6). n_sub_min 8 runs
# the literal reading: if the outcome moves, the contacts are not resolved at n_sub 2.
# Paired trial by trial with screening-phi0.07.yaml (seed 2019, seeds: point, same grid point).
name: reference-case-ablation-snapped-n-sub-8-phi0.07
description: Reference case ablation - n_sub 8, the paper's rule read for Ad_w 0 (screening, snapped w/d 1.833), phi 0.07
seed: 2019
trials: 4
seeds: point
scene:
  fidelity: screening
  n_sub_min: 8
grid:
  w_d: 1.8
  G: 8.0e6
  phi: 0.07
