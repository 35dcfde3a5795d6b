# Reference-case ablation "ridge length": the paper gives the ridges' height (a/d 0.1) and count
# (five over l/d 20, figure 6) but not their streamwise length; the project's 1 d is a choice
# (docs/design.md §3). Here the ridges are 2 d long, everything else as ablation-subgrid.yaml
# (screening tier, sub-grid walls, exact w/d 1.8 and a/d 0.1), the same seeds (seed 2019,
# seeds: point), so the comparison is paired trial by trial.
name: reference-case-ablation-ridge-length-2
description: Reference case ablation - ridge length 2 d instead of 1 d (screening, sub-grid walls), phi 0.14
seed: 2019
trials: 4
seeds: point
scene:
  fidelity: screening
  walls: subgrid
  ridge:
    length_d: 2
grid:
  w_d: 1.8
  G: 8.0e6
  phi: 0.14
