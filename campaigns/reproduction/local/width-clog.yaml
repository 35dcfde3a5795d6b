# Reduced local run of claim 2's "clogging at w/d 2.4 and 2.6" (≥ 1 of 20 at φ̄ 0.36, G 8 MPa/m).
# "Clogging" claim, so the only reduction is a shorter D̄ (25), which can only lower P: a clog here
# stands; the "P < 0.95" part and w/d* cannot be decided by it. Standard tier (d/δx 8; budget on the
# page): it realises w/d 2.375 and 2.625, where the screening tier's lattice would give 2.333 and
# 2.667 (next to the no-clogging width 2.7).
name: reproduction-width-clog-local
description: "Claim 2 (clogging at 2.4, 2.6), reduced: D 25 (lowers P), standard tier"
seed: 2023
trials: 20
scene:
  fidelity: standard
  stop_D: 25
grid:
  w_d: [2.4, 2.6]
  G: 8.0e6
  phi: 0.36
