# Reference-case diagnostic: the paper's code's PSM sharing rule (scene.mapping tclb) at φ̄ 0.07 on
# the screening tier's snapped geometry, the clog window six times the default (120 d/⟨v⟩
# instead of 20). Same seeds as ablation-snapped-tclb-mapping-phi0.07.yaml (seed 2019, seeds:
# point), so each trial follows its pair's trajectory up to the stall its pair was classed
# clogged at, then keeps stepping in it: does the deposit hold for six windows, and does the
# fluid stay healthy in a long-standing deposit under this rule (the paper-tier tclb trial
# failed at ρ 1.8 inside its deposit after about 100 d/⟨v⟩ of slowed flow)? Its trials' health
# series say how the densest node's |ρ − 1| evolves.
name: reference-case-ablation-snapped-tclb-mapping-phi0.07-window120
description: Reference case diagnostic - the paper's code's PSM sharing rule at phi 0.07 (screening, snapped w/d 1.833), clog window 120 d/<v>
seed: 2019
trials: 4
seeds: point
scene:
  fidelity: screening
  mapping: tclb
  clog_window_d: 120.0
grid:
  w_d: 1.8
  G: 8.0e6
  phi: 0.07
