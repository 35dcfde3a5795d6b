# Reduced local run of claim 2's "no clogging at w/d 2.2 and 2.7" (0 of 20 at φ̄ 0.36, G 8 MPa/m).
# "No clogging" claim, so the reductions are a smaller cell (h/d 8, l/d 12 instead of 15, 20), which
# can only raise P: a pass (0 of 20) here stands, a clog does not refute. Full D̄ 200. Screening tier
# (its measured error budget is on the page; it realises w/d 2.167 and 2.667).
name: reproduction-width-no-clog-local
description: "Claim 2 (no clogging at 2.2, 2.7), reduced: h/d 8, l/d 12 (raise P), screening tier"
seed: 2023
trials: 20
scene:
  fidelity: screening
  h_d: 8
  l_d: 12
grid:
  w_d: [2.2, 2.7]
  G: 8.0e6
  phi: 0.36
