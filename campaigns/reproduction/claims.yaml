# The paper's conclusions as data (python -m analysis.reproduction; make reproduction-page).
# Each claim: the campaigns it reads (campaign names; local/ ones are reduced), its statistic, its
# pass rules (all must hold; rule kinds in clogcampaign/claims.py) and where it is in the paper.
# reference-case-paper is the reference-case study's paper-tier campaign
# (campaigns/reference-case/paper.yaml, records/reference-case-paper): claim 1's scene exactly;
# reference-case-paper-tclb-mapping the same scene with the paper's code's sharing rule
# (campaigns/reference-case/paper-tclb-mapping.yaml), claim 1 read a second way.
# Mechanical unless stated; mu 1. An arch-size rule (arch_n_in) asks that at least `share` of the
# censused clogs have their arch size in the list: the paper shows typical arches (figure 14), not
# every one, so a majority is the test. A claim's `pooled` groups read the trials of campaigns of
# one scene as one sample, besides each campaign's own reading (count rules only).
title: "Reproduction of the conclusions of Di Vaira et al. (2023)"
claims:
  - id: reference
    title: "Reference case clogs at low φ̄: w/d 1.8, St 0.105 (G 8 MPa/m)"
    paper: {source: "figures 9(c), 12, 22", value: "five trials at φ̄ 0.07 arrest; φ̄5 below 0.07"}
    campaigns: [reproduction-reference, reproduction-reference-local, reference-case-paper]
    statistic: P
    rules:
      - {at_least: 6, of: 10, at: {w_d: 1.8, phi: 0.07}}
    # the same scene, tier and model in both campaigns, own seeds: their trials at φ̄ 0.07 are
    # draws of one P (analysis.verdicts refuses the pool if their scenes or seeds say otherwise)
    pooled: [[reproduction-reference, reference-case-paper]]
    # the reference-case study's ablations on the same case (docs/reference-case.md)
    ablations: campaigns/reference-case/study.yaml
  - id: reference-tclb
    title: "Reference case with the paper's code's PSM sharing rule (scene.mapping tclb)"
    paper: {source: "figures 9(c), 12, 22; the rule of the paper's LBM code, docs/design.md §8 item 12", value: "five trials at φ̄ 0.07 arrest; φ̄5 below 0.07"}
    campaigns: [reference-case-paper-tclb-mapping]
    statistic: P
    rules:
      - {at_least: 6, of: 10, at: {w_d: 1.8, phi: 0.07}}
  - id: width-no-clog
    title: "No clogging at w/d 2.2 and 2.7 (constant G 8 MPa/m)"
    paper: {source: "figure 13, §4.1", value: "no clog at φ̄ up to 0.36 at w/d 2.2 and 2.7"}
    campaigns: [reproduction-width, reproduction-width-no-clog-local]
    statistic: P
    rules:
      - {none_of: 20, at: {w_d: 2.2, phi: 0.36}}
      - {none_of: 20, at: {w_d: 2.7, phi: 0.36}}
  - id: width-clog
    title: "Clogging, not certain, at w/d 2.4 and 2.6 (constant G 8 MPa/m)"
    paper: {source: "figure 13, §4.1", value: "clogs at φ̄ 0.36 at w/d 2.4 and 2.6, with P < 0.95 (no φ̄95)"}
    campaigns: [reproduction-width, reproduction-width-clog-local]
    statistic: P
    rules:
      - {at_least: 1, of: 20, at: {w_d: 2.4, phi: 0.36}}
      - {at_least: 1, of: 20, at: {w_d: 2.6, phi: 0.36}}
      - {P_below: 0.95, of: 20, at: {w_d: 2.4, phi: 0.36}}
      - {P_below: 0.95, of: 20, at: {w_d: 2.6, phi: 0.36}}
  - id: width-star
    title: "The widest clogging width w/d* = 2.6"
    paper: {source: "figure 13, §4.1", value: "w/d* = 2.6"}
    campaigns: [reproduction-width]
    statistic: P
    rules:
      - {w_star: 2.6, of: 20, at: {phi: 0.36}}
  - id: high-st
    title: "High-St branch: P falls with St (St 0.84 through d = 10 µm, G 8 MPa/m, w/d 1.8)"
    paper: {source: "figure 16", value: "φ̄5 above the reference case's φ̄5"}
    campaigns: [reproduction-high-st]
    statistic: phi5
    rules:
      - {phi5_above: {claim: reference, beyond_ci: true}, of: 10, at: {w_d: 1.8}}
  - id: adhesion
    title: "Strong wall adhesion clogs at φ̄ 0.01 (A132 18.7e-21 J, A131 10e-21 J, G 2 MPa/m)"
    paper: {source: "figure 18(a)", value: "P ≥ 0.95 at φ̄ 0.01 (Ad_w ≈ 37, St ≈ 0.026). Here these Hamaker constants and G give Ad_w 67, Ad_p 17 (clog plan): a stronger wall adhesion than the paper's point, which can only raise P"}
    campaigns: [reproduction-adhesion, reproduction-adhesion-local]
    statistic: P
    rules:
      - {at_least: 18, of: 20, at: {w_d: 1.8, phi: 0.01}}
      - {P_at_least: 0.95, of: 20, at: {w_d: 1.8, phi: 0.01}}
  - id: arch-size-narrow
    title: "Arches of two or three particles at w/d 1.8"
    paper: {source: "figure 14(a), §4.1 and §5", value: "initial arches of n = 2 or 3 at w/d 1.8 (n = ⌈w/d⌉ + 1 = 3; two-particle arches for w/d ≤ 2)"}
    campaigns: [reproduction-reference, reproduction-reference-local, reference-case-paper]
    statistic: arch_n
    rules:
      - {arch_n_in: [2, 3], share: 0.5, of: 5, at: {w_d: 1.8}}
  - id: arch-size-wide
    title: "Arches of four particles in the clogs at w/d 2.4 and 2.6"
    paper: {source: "figure 14(b), §4.1 and §5", value: "n = 4 at w/d 2.4 (n = ⌈w/d⌉ + 1 = 4 at 2.4 and 2.6)"}
    campaigns: [reproduction-width, reproduction-width-clog-local]
    statistic: arch_n
    rules:
      - {arch_n_in: [4], share: 0.5, of: 3, at: {w_d: 2.4}}
      - {arch_n_in: [4], share: 0.5, of: 3, at: {w_d: 2.6}}
