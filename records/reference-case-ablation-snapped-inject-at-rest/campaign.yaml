# Reference-case ablation "injection rule": new particles start at rest instead of at the
# ε-weighted local fluid velocity (scene.inject_velocity rest). The paper says only that particles
# are "added constantly to the injection region such that φ̄ is maintained" (§3.1); where and at
# what rate are the same here (random non-overlapping positions in z ∈ [l/10, l/5], topped up to
# φ̄ every 0.05 d/⟨v⟩). Screening tier, snapped geometry (w/d 1.833), paired trial by trial with the
# w/d 1.8 point of width-screening.yaml (seed 2019, seeds: point).
name: reference-case-ablation-snapped-inject-at-rest
description: Reference case ablation - injected particles start at rest (screening, snapped w/d 1.833), phi 0.14
seed: 2019
trials: 4
seeds: point
scene:
  fidelity: screening
  inject_velocity: rest
grid:
  w_d: 1.8
  G: 8.0e6
  phi: 0.14
