# Figure 13 at the screening tier (d/δx = 6) in a reduced scene (D̄ = 50, shorter cell): a screening
# run of the same design. Its dataset and report say "screening fidelity, reduced scene"; do not
# read it as the paper's numbers.
name: paper-fig13-width-reduced
description: Mechanical clogging vs w/d at constant G (figure 13 design), screening tier, reduced scene
seed: 2023
trials: 1
scene:
  h_d: 8
  l_d: 12
  stop_D: 50
  fidelity: screening        # d/δx 6, BGK τ 1, f64
grid:
  w_d: [1.2, 1.5, 1.8, 2.1, 2.4, 2.7]
  G: 8.0e6
  phi: {start: 0.04, stop: 0.36, step: 0.04}
