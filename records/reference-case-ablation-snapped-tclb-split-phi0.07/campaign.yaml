# Reference-case ablation of the ablation: which part of the paper's code's PSM sharing rule makes
# the screening trials at φ̄ 0.07 clog (ablation-snapped-tclb-mapping-phi0.07.yaml: 3 of 3, where
# this solver's rule gave 0 of 3)? mapping tclb_split keeps that rule's reach (every particle
# within R + √3 of a node takes part) and its plain-mean solid velocity, but splits the node force
# by ε share as this solver does, so no force is counted twice (docs/design.md §8 item 12). If it
# clogs like tclb, the force count is not what clogs; if it flows like this solver's rule, it is.
# Paired trial by trial with screening-phi0.07.yaml and ablation-snapped-tclb-mapping-phi0.07.yaml
# (seed 2019, seeds: point, same grid point).
name: reference-case-ablation-snapped-tclb-split-phi0.07
description: Reference case ablation - the paper's code's reach and solid velocity with the force split by eps share (screening, snapped w/d 1.833), phi 0.07
seed: 2019
trials: 4
seeds: point
scene:
  fidelity: screening
  mapping: tclb_split
grid:
  w_d: 1.8
  G: 8.0e6
  phi: 0.07
