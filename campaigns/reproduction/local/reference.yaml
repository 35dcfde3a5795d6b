# Reduced local run of claim 1 (≥ 6 of 10 clog at φ̄ 0.07, w/d 1.8, G 8 MPa/m). "Clogging" claim, so
# the only scene reduction is a shorter D̄ (50 instead of 200), which can only lower P: a pass here
# stands, a failure does not. Screening tier (d/δx 6): its measured error budget is on the page, and
# it realises w/d 1.833 (a/d 0.167) instead of 1.8 (docs/reference-case.md measures that effect).
name: reproduction-reference-local
description: "Claim 1, reduced: D 50 (lowers P), screening tier, phi 0.07, 10 trials"
seed: 2023
trials: 10
scene:
  fidelity: screening
  stop_D: 50
grid:
  w_d: 1.8
  G: 8.0e6
  phi: 0.07
