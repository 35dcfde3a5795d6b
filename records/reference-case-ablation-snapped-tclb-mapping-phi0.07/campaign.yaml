# Reference-case ablation "the paper's own PSM sharing rule" (scene.mapping tclb: every particle
# within R + √3 δx of a node takes part there, the plain mean of their velocities, each receives
# the node's whole force; docs/design.md §8) on the screening tier's snapped geometry at φ̄ 0.07,
# where this solver's rule is not expected to clog. Paired trial by trial with
# screening-phi0.07.yaml (seed 2019, seeds: point).
name: reference-case-ablation-snapped-tclb-mapping-phi0.07
description: Reference case ablation - the paper's code's PSM sharing rule (screening, snapped w/d 1.833), phi 0.07
seed: 2019
trials: 4
seeds: point
scene:
  fidelity: screening
  mapping: tclb
grid:
  w_d: 1.8
  G: 8.0e6
  phi: 0.07
