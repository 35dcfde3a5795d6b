# Reduced local run of claim 4 (≥ 18 of 20 clog at φ̄ 0.01, strong wall adhesion, G 2 MPa/m).
# "Clogging" claim, so the only reduction is a shorter D̄ (25), which can only lower P: a pass here
# stands, a failure does not. Screening tier (budget on the page; realised w/d 1.833).
name: reproduction-adhesion-local
description: "Claim 4, reduced: D 25 (lowers P), screening tier, phi 0.01, 20 trials"
seed: 2023
trials: 20
scene:
  fidelity: screening
  stop_D: 25
grid:
  w_d: 1.8
  G: 2.0e6
  A132: 18.7e-21
  A131: 10.0e-21
  phi: 0.01
