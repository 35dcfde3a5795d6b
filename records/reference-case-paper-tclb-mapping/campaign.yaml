# The reference case at the paper tier (d/δx 10, w/d 1.8 exactly), φ̄ 0.07, with the paper's own
# code's PSM sharing rule (scene.mapping tclb: every particle within R + √3 δx of a node takes part
# there, the solid velocity is the plain mean of theirs, each gets the node's whole force). The
# paper's figure 9(c) shows five trials at this case that clog; paper.yaml's trials here (this
# solver's rule) did not clog in 2 of 2 by D̄ 200. On the snapped screening geometry the rule
# clogged its paired trial at D̄ 29 where the baseline clogged at D̄ 87.
name: reference-case-paper-tclb-mapping
description: Reference case w/d 1.8, G 8 MPa/m, paper tier, the paper's code's PSM sharing rule, phi 0.07
seed: 2019
trials: 4
seeds: point
scene:
  fidelity: paper
  mapping: tclb
grid:
  w_d: 1.8
  G: 8.0e6
  phi: 0.07
