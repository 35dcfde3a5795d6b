# The reference case at the screening tier's snapped geometry (halfway bounce-back: w/d 1.833,
# a/d 0.167) at the paper's φ̄ 0.07, this solver's PSM sharing rule: the baseline that
# ablation-snapped-tclb-mapping-phi0.07.yaml is paired with, trial by trial (seed 2019,
# seeds: point: the same injection seeds at the same point). At φ̄ 0.14 both rules clogged every
# trial on this geometry (P cannot move there); at φ̄ 0.07 the paper-tier trials of this rule
# did not clog by D̄ 200 (2 of 2), so P can show the rule's effect here.
name: reference-case-screening-phi0.07
description: Reference case at the screening tier (snapped w/d 1.833), phi 0.07, this solver's sharing rule
seed: 2019
trials: 4
seeds: point
scene:
  fidelity: screening
grid:
  w_d: 1.8
  G: 8.0e6
  phi: 0.07
