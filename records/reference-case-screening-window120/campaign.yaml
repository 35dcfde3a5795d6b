# Reference-case diagnostic, the control of ablation-snapped-tclb-mapping-phi0.07-window120.yaml:
# this solver's sharing rule on the screening tier's snapped geometry at φ̄ 0.14, where its
# trials clog (width-screening.yaml, w/d 1.8: D̄ 87, 97, 93), with the clog window six times the
# default (120 d/⟨v⟩). Same seeds as width-screening.yaml's w/d 1.8 point (seed 2019, seeds:
# point), so each trial follows its pair to the stall its pair was classed clogged at, then keeps
# stepping in the deposit. Under the paper's code's rule the largest |ρ − 1| grew from 0.04 to
# 0.3 as its deposit formed (at nodes inside particles resting on a ridge); does it under this
# solver's rule? The trials' health series answer it.
name: reference-case-screening-window120
description: Reference case diagnostic - this solver's sharing rule at phi 0.14 (screening, snapped w/d 1.833), clog window 120 d/<v>
seed: 2019
trials: 4
seeds: point
scene:
  fidelity: screening
  clog_window_d: 120.0
grid:
  w_d: 1.8
  G: 8.0e6
  phi: 0.14
