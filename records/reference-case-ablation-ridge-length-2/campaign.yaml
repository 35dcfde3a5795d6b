# Reference-case ablation "ridge length": the paper gives the ridges' height (a/d 0.1) and count
# (five over l/d 20, figure 6) but not their streamwise length; the project's 1 d is a choice
# (docs/design.md §3). Here the ridges are 2 d long (12 nodes), everything else as the w/d 1.8 point of
# width-screening.yaml (screening tier, halfway bounce-back, snapped w/d 1.833, a/d 0.167), the
# same seeds (seed 2019, seeds: point), so the comparison is paired trial by trial. (Sub-grid
# walls failed numerically in coupled trials: ablation-subgrid.yaml.)
name: reference-case-ablation-ridge-length-2
description: Reference case ablation - ridge length 2 d instead of 1 d (screening, snapped w/d 1.833), phi 0.14
seed: 2019
trials: 4
seeds: point
scene:
  fidelity: screening
  ridge:
    length_d: 2
grid:
  w_d: 1.8
  G: 8.0e6
  phi: 0.14
