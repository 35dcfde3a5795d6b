# Reference-case ablation at φ̄ 0.07, where this solver's rule did not clog by D̄ 200 in 3 of 3
# screening trials (screening-phi0.07.yaml) and the paper's code's sharing rule clogged in 3 of 3:
# at φ̄ 0.14 nearly every trial clogs, so an ablation that raises P cannot show there. The lattice spheres mapped with R + ΔR so their drag matches Zick & Homsy (the screening numerics, d/δx 6).
# Paired trial by trial with screening-phi0.07.yaml (seed 2019, seeds: point, same grid point).
name: reference-case-ablation-snapped-calibrated-radius-phi0.07
description: Reference case ablation - calibrated hydrodynamic radius (screening, snapped w/d 1.833), phi 0.07
seed: 2019
trials: 4
seeds: point
scene:
  fidelity: custom
  resolution: 6
  collision: bgk
  tau: 1.0
  precision: f64
  hydrodynamic_radius: calibrated
grid:
  w_d: 1.8
  G: 8.0e6
  phi: 0.07
