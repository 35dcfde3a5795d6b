# Reference-case ablation "the paper's own PSM sharing rule" on the screening tier's snapped
# geometry (halfway bounce-back: w/d 1.833, a/d 0.167): scene.mapping tclb, as the paper's LBM
# code (TCLB models/particles/d3q27_PSM) couples particles, where this solver differs from it
# (docs/design.md §8). Every particle whose centre lies within R + √3 δx of a node takes part
# there, the node's solid velocity is the plain mean of their velocities, and each of them
# receives the node's whole force, so particles closer than √3 δx share forces at contacts.
# Paired trial by trial with the w/d 1.8 point of width-screening.yaml (seed 2019, seeds: point).
name: reference-case-ablation-snapped-tclb-mapping
description: Reference case ablation - the paper's code's PSM sharing rule (screening, snapped w/d 1.833), phi 0.14
seed: 2019
trials: 4
seeds: point
scene:
  fidelity: screening
  mapping: tclb
grid:
  w_d: 1.8
  G: 8.0e6
  phi: 0.14
