# What docs/reference-case.md shows (python -m analysis.reference_case; make reference-case-page).
title: "The paper's reference case: w/d 1.8, G 8 MPa/m (St 0.105), mechanical"
intro: >
  Figure 9(c) of Di Vaira et al. (2023) shows five trials at w/d 1.8, St 0.1, φ̄ 0.07 (h/d 15,
  l/d 20) whose exit rate falls as arches propagate to a clog within D̄ 200. Here: P at that case
  at the paper tier, the coarser tiers, and ablations that ask how much of P the tiers' snapped
  geometry and the project's modelling choices decide. Where the ablations point so far (the
  counts are in "What moves P so far" below): at φ̄ 0.07 this solver's PSM sharing rule does not
  clog, the paper's code's rule does, and that rule with its node force counted once
  (mapping tclb_split, same reach and solid velocity) does not. So the part of the paper's
  code's rule that clogs is its force count, which gives particles standing in contact about a
  fifth more load than the flow gives them (the section on the sharing rules and a deposit,
  below; docs/design.md §8 item 12).
sections:
  - title: Paper tier (d/δx 10, realised w/d 1.8 exactly), φ̄ 0.07 and 0.14
    store: records/reference-case-paper
  - title: "Paper tier, the reproduction campaign's φ̄ 0.07 point (the same scene, its own seeds)"
    store: records/reproduction-reference
    select: {phi: 0.07}
    note: >
      campaigns/reproduction/reference.yaml (claim 1 of docs/reproduction.md: ≥ 6 of 10 clog at
      φ̄ 0.07) is the scene of the section above exactly: paper tier, full paper scene, w/d 1.8,
      G 8 MPa/m, this solver's sharing rule; its seed is 2023, so its trials are new draws of the
      same P. The reproduction page reads the two campaigns' φ̄ 0.07 trials pooled, after checking
      that their scene, tier, derived quantities and seeds allow it (analysis.verdicts.pool_obstacle).
      Only the φ̄ 0.07 point of its φ̄ sweep is shown here.
  - title: "Paper tier with the paper's own code's PSM sharing rule (mapping tclb), φ̄ 0.07"
    store: records/reference-case-paper-tclb-mapping
    note: >
      The test of the lead from the screening ablation below: the rule of the paper's LBM code
      (every particle within R + √3 δx of a node takes part there, the plain mean of their
      velocities, each gets the node's whole force) at the paper's resolution and exact
      geometry. It is not paired with the section above: that campaign gives each trial its own
      seed. Its first trial failed the density check (ρ 1.8 at the first layer over the fourth
      ridge, inside its deposit) before the diagnosis named the PSM weight at the node. What such
      failures are (docs/design.md §8 item 13): the NEBB operator moves fluid mass into the
      interior of particles standing in the flow, lbmpy's NEBB too; in this rule's screening
      deposits every node above |ρ − 1| 0.05 but one lay inside a particle, none in the free
      fluid. What the rule does to a deposit (docs/design.md §8 item 12, measured on a
      paper-tier deposit of this solver's rule by mapping the same state both ways): particles
      standing with three or more contacts get 1.23× the streamwise force the flow gives them,
      isolated moving particles the same force. Since the density check reads only the nodes no particle covers fully (the flow
      does not see the interior excess, §8 item 13), the trial is retried with `--retry-failed`;
      its failed record is kept beside the new one.
  - title: Paper tier, φ̄ 0.14 first (the same trials as the paper-tier campaign's φ̄ 0.14 point)
    store: records/reference-case-paper-dense
  - title: Standard tier (d/δx 8, realised w/d 1.75), coarse P(φ̄)
    store: records/reference-case-standard
  - title: "Realised width at the screening tier: w/d 1.8 → 1.833 (W_r 2 d) and 1.7 → 1.667 (W_r 1.833 d)"
    store: records/reference-case-width-screening
    note: >
      At constant G. At W_r = w + a = 2 d two wall-riding particles touch only when exactly side by
      side; at W_r 1.833 d they touch up to a spanwise offset of 0.55 d (the arch-hold section).
      The two widths are two grid points, so they ran different seeds (seeds: point gives
      campaigns that differ only in the scene the same seeds at the same point, as the ablations
      below use; the campaign file's comment that says otherwise is wrong).
  - title: "Screening tier with sub-grid walls: exact w/d 1.8, a/d 0.1 (W_r 1.9 d), φ̄ 0.14"
    store: records/reference-case-ablation-subgrid
    note: >
      The baseline of the modelling ablations below: the paper's geometry at d/δx 6, walls and
      ridge faces placed exactly (scene.walls subgrid), the same seeds as every ablation-*.yaml
      and as the snapped width-screening w/d 1.8 point (seed 2019, seeds: point). Its first
      trial and that of the next section failed numerically (the fluid Mach check, D̄ 52 and 23):
      a local density excursion at the first fluid layer under a particle close to the wall
      grows from the first hundred steps; the bare cell is stable (|ρ − 1| ≤ 0.0022 over 5 000
      steps). The modelling ablations therefore run on the snapped geometry further down. Coupled
      trials have since taken the linear sub-grid scheme with halfway bounce-back on links a
      particle covers, which held past D̄ 30 on the seed that failed at D̄ 23 (docs/design.md
      §4.8); these two trials are to be rerun with it (`clog run --retry-failed`).
  - title: "Ablation: pressure-gradient force G V_p on particles off (screening, sub-grid walls), φ̄ 0.14"
    store: records/reference-case-ablation-no-pressure-force
    note: >
      The trial's particles normally feel G V_p along the flow besides the momentum exchange (the
      body force stands for the pressure gradient); the paper does not say whether its code did.
  - title: "Ablation: calibrated hydrodynamic radius R + ΔR (d/δx 6, sub-grid walls), φ̄ 0.14"
    store: records/reference-case-ablation-calibrated-radius
    note: >
      The screening tier's numerics under fidelity custom with particles mapped at R + ΔR (ΔR 0.266
      δx), so the PSM sphere's drag matches Zick & Homsy; contacts keep the physical radius.
  - title: "Ablation: pressure-gradient force G V_p on particles off (screening, snapped geometry w/d 1.833), φ̄ 0.14"
    store: records/reference-case-ablation-snapped-no-pressure-force
    note: >
      Paired trial by trial with the w/d 1.8 point of the width-screening section (the same tier,
      geometry and seeds). The paper's own LBM (TCLB, models/particles/d3q27_PSM) weights the body
      force by (1 − B) like this solver, so its particles felt G V_p only if its LIGGGHTS input
      added it; the paper does not say. The sub-grid-wall variant above failed numerically.
  - title: "Ablation: calibrated hydrodynamic radius R + ΔR (screening numerics, snapped w/d 1.833), φ̄ 0.14"
    store: records/reference-case-ablation-snapped-calibrated-radius
    note: >
      Paired with the width-screening w/d 1.8 point. Particles are mapped at R + ΔR (ΔR 0.266 δx)
      so the PSM sphere's drag matches Zick & Homsy at d/δx 6 (the nominal sphere's drag is 26 %
      from it there: the tier's sphere_drag error); contacts keep the physical radius.
  - title: "Ablation: the paper's own PSM sharing rule (screening, snapped w/d 1.833), φ̄ 0.14"
    store: records/reference-case-ablation-snapped-tclb-mapping
    note: >
      scene.mapping tclb, the rule of the paper's LBM code: every particle within R + √3 δx of a
      node takes part there, the solid velocity is the plain mean of theirs, and each receives
      the node's whole force (so forces at contacts count once per particle). Paired with the
      width-screening w/d 1.8 point.
  - title: "Screening tier, snapped w/d 1.833, φ̄ 0.07 (this solver's sharing rule)"
    store: records/reference-case-screening-phi0.07
    note: >
      The baseline of the next section at the paper's φ̄ 0.07, where the paper-tier trials of this
      solver's rule did not clog by D̄ 200; at φ̄ 0.14 every trial of either rule clogged on this
      geometry, so P could not show the rule's effect there. Seed 2019, seeds: point.
  - title: "Ablation: the paper's own PSM sharing rule (screening, snapped w/d 1.833), φ̄ 0.07"
    store: records/reference-case-ablation-snapped-tclb-mapping-phi0.07
    note: >
      scene.mapping tclb at φ̄ 0.07, paired trial by trial with the section above.
  - title: "Diagnostic: the paper's code's sharing rule at φ̄ 0.07 with a clog window of 120 d/⟨v⟩ (screening, snapped w/d 1.833)"
    store: records/reference-case-ablation-snapped-tclb-mapping-phi0.07-window120
    note: >
      The section above's trials on the same seeds, the clog window six times the default: each
      follows its pair up to the stall its pair was classed clogged at, then keeps stepping. Does
      the stall hold for six windows (P here against P above), and does the fluid stay healthy
      in a long-standing deposit under this rule? The paper-tier trial of this rule failed at
      ρ 1.8 inside its deposit after about 100 d/⟨v⟩ of slowed flow.
  - title: "Diagnostic: this solver's sharing rule at φ̄ 0.14 with a clog window of 120 d/⟨v⟩ (screening, snapped w/d 1.833)"
    store: records/reference-case-screening-window120
    note: >
      The control of the section above: a deposit of this solver's rule held six windows, on the
      seeds of the width-screening w/d 1.8 point (whose trials clogged at D̄ 87, 97 and 93). Does
      the largest |ρ − 1| grow in it as it does under the paper's code's rule?
  - title: "Ablation: injected particles start at rest (screening, snapped w/d 1.833), φ̄ 0.14"
    store: records/reference-case-ablation-snapped-inject-at-rest
    note: >
      The injection rule's one free choice the paper leaves open besides the place and rate: new
      particles start at rest instead of at the local fluid velocity. Paired with the
      width-screening w/d 1.8 point.
  - title: "Ablation: ridge length 0.5 d instead of 1 d (screening, snapped w/d 1.833), φ̄ 0.14"
    store: records/reference-case-ablation-ridge-length-0.5
    note: >
      The paper gives the ridges' height (a/d 0.1) and count (five over l/d 20) but not their
      streamwise length; 1 d is the project's choice. Shorter ridges leave longer recessed stretches
      between the ridge pairs.
  - title: "Ablation: ridge length 2 d instead of 1 d (screening, snapped w/d 1.833), φ̄ 0.14"
    store: records/reference-case-ablation-ridge-length-2
    note: >
      Ridges 2 d long: each constriction of aperture w − a is twice as long, so a particle pair
      spends twice the distance at the narrowest gap.
  - title: "Ablation: ridge length 2 d instead of 1 d (screening, snapped w/d 1.833), φ̄ 0.07"
    store: records/reference-case-ablation-ridge-length-2-phi0.07
    note: >
      The ridge-length ablation at φ̄ 0.07, where this solver's rule did not clog in 3 of 3
      screening trials (at φ̄ 0.14 nearly every trial clogs, so an ablation that raises P cannot
      show there). Paired with the screening φ̄ 0.07 section. A triangular profile has no
      ablation: at the screening and paper tiers the ridge is one node high, so a stair-cased
      triangle is no ridge shape at all, and sub-grid walls take rectangular ridges only.
  - title: "Ablation: ridge length 0.5 d instead of 1 d (screening, snapped w/d 1.833), φ̄ 0.07"
    store: records/reference-case-ablation-ridge-length-0.5-phi0.07
    note: >
      The ridge-length ablation in the direction that can raise P at φ̄ 0.07: at φ̄ 0.14 the
      0.5 d ridges' pair clogged earlier (D̄ 68.6 against 86.9) and the 2 d ridges' pair did not
      clog at all. Paired with the screening φ̄ 0.07 section.
  - title: "Ablation: injected particles start at rest (screening, snapped w/d 1.833), φ̄ 0.07"
    store: records/reference-case-ablation-snapped-inject-at-rest-phi0.07
    note: >
      The injection ablation at φ̄ 0.07, paired with the screening φ̄ 0.07 section.
  - title: "Ablation: n_sub 8 for 2, the paper's §2.3 rule read for Ad_w 0 (screening, snapped w/d 1.833), φ̄ 0.07"
    store: records/reference-case-ablation-snapped-n-sub-8-phi0.07
    note: >
      The sub-stepping ablation, paired with the screening φ̄ 0.07 section. Here n_sub is set by
      the contact bound, 20 DEM steps per Hertz contact: 2 at the screening tier, 1 at the paper
      tier. The paper's §2.3 ends "a maximum n_sub = 8 is employed for Ad_w ≲ 9"; read literally
      that is 8 for this mechanical scene (Ad_w 0), where the project applies the rule only to an
      electrostatic wall (docs/design.md §4.6). scene.n_sub_min 8 runs that reading.
  - title: "Ablation: calibrated hydrodynamic radius R + ΔR (screening numerics, snapped w/d 1.833), φ̄ 0.07"
    store: records/reference-case-ablation-snapped-calibrated-radius-phi0.07
    note: >
      The hydrodynamic-radius ablation at φ̄ 0.07 (d/δx 6, BGK τ 1, the lattice spheres mapped
      with R + ΔR so their drag matches Zick & Homsy), paired with the screening φ̄ 0.07 section.
  - title: "Ablation: the paper's code's reach and solid velocity, the force counted once (mapping tclb_split; screening, snapped w/d 1.833), φ̄ 0.07"
    store: records/reference-case-ablation-snapped-tclb-split-phi0.07
    note: >
      Which part of the paper's code's sharing rule clogs the φ̄ 0.07 trials? This rule keeps
      its reach (every particle within R + √3 of a node takes part) and its plain-mean solid
      velocity, and splits the node force by ε share as this solver does, so no force is counted
      twice (docs/design.md §8 item 12). Paired with the screening φ̄ 0.07 section and with the
      tclb section at φ̄ 0.07.
comparisons:
  - label: "paper tier: the paper's code's sharing rule vs this solver's, w/d 1.8"
    a: {store: records/reference-case-paper}
    b: {store: records/reference-case-paper-tclb-mapping}
  - label: "paper tier (W_r 1.9 d) vs screening (W_r 2 d), w/d 1.8"
    a: {store: records/reference-case-paper-dense}
    b: {store: records/reference-case-width-screening, select: {w_d: 1.8}}
  - label: "screening, realised w/d 1.667 (W_r 1.833 d) vs 1.833 (W_r 2 d)"
    a: {store: records/reference-case-width-screening, select: {w_d: 1.8}}
    b: {store: records/reference-case-width-screening, select: {w_d: 1.7}}
  - label: "screening, sub-grid walls (W_r 1.9 d, exact) vs snapped (W_r 2 d), w/d 1.8"
    a: {store: records/reference-case-width-screening, select: {w_d: 1.8}}
    b: {store: records/reference-case-ablation-subgrid}
  - label: "pressure-gradient force off vs on (screening, sub-grid walls)"
    a: {store: records/reference-case-ablation-subgrid}
    b: {store: records/reference-case-ablation-no-pressure-force}
  - label: "calibrated hydrodynamic radius vs nominal (d/δx 6, sub-grid walls)"
    a: {store: records/reference-case-ablation-subgrid}
    b: {store: records/reference-case-ablation-calibrated-radius}
  - label: "pressure-gradient force off vs on (screening, snapped w/d 1.833)"
    a: {store: records/reference-case-width-screening, select: {w_d: 1.8}}
    b: {store: records/reference-case-ablation-snapped-no-pressure-force}
  - label: "calibrated hydrodynamic radius vs nominal (screening numerics, snapped w/d 1.833)"
    a: {store: records/reference-case-width-screening, select: {w_d: 1.8}}
    b: {store: records/reference-case-ablation-snapped-calibrated-radius}
  - label: "the paper's code's PSM sharing rule vs this solver's (screening, snapped w/d 1.833)"
    a: {store: records/reference-case-width-screening, select: {w_d: 1.8}}
    b: {store: records/reference-case-ablation-snapped-tclb-mapping}
    pool: "the paper's code's PSM sharing rule vs this solver's (screening, snapped w/d 1.833)"
  - label: "the paper's code's PSM sharing rule vs this solver's (screening, snapped w/d 1.833), φ̄ 0.07"
    a: {store: records/reference-case-screening-phi0.07}
    b: {store: records/reference-case-ablation-snapped-tclb-mapping-phi0.07}
    pool: "the paper's code's PSM sharing rule vs this solver's (screening, snapped w/d 1.833)"
  - label: "clog window 120 vs 20 d/⟨v⟩, the paper's code's sharing rule (screening, snapped w/d 1.833), φ̄ 0.07"
    a: {store: records/reference-case-ablation-snapped-tclb-mapping-phi0.07}
    b: {store: records/reference-case-ablation-snapped-tclb-mapping-phi0.07-window120}
  - label: "clog window 120 vs 20 d/⟨v⟩, this solver's sharing rule (screening, snapped w/d 1.833), φ̄ 0.14"
    a: {store: records/reference-case-width-screening, select: {w_d: 1.8}}
    b: {store: records/reference-case-screening-window120}
  - label: "injected at rest vs at the local fluid velocity (screening, snapped w/d 1.833)"
    a: {store: records/reference-case-width-screening, select: {w_d: 1.8}}
    b: {store: records/reference-case-ablation-snapped-inject-at-rest}
  - label: "ridge length 0.5 d vs 1 d (screening, snapped w/d 1.833)"
    a: {store: records/reference-case-width-screening, select: {w_d: 1.8}}
    b: {store: records/reference-case-ablation-ridge-length-0.5}
  - label: "ridge length 2 d vs 1 d (screening, snapped w/d 1.833)"
    a: {store: records/reference-case-width-screening, select: {w_d: 1.8}}
    b: {store: records/reference-case-ablation-ridge-length-2}
  - label: "ridge length 2 d vs 1 d (screening, snapped w/d 1.833), φ̄ 0.07"
    a: {store: records/reference-case-screening-phi0.07}
    b: {store: records/reference-case-ablation-ridge-length-2-phi0.07}
  - label: "injected at rest vs at the local fluid velocity (screening, snapped w/d 1.833), φ̄ 0.07"
    a: {store: records/reference-case-screening-phi0.07}
    b: {store: records/reference-case-ablation-snapped-inject-at-rest-phi0.07}
  - label: "n_sub 8 vs 2 (the paper's rule read for Ad_w 0; screening, snapped w/d 1.833), φ̄ 0.07"
    a: {store: records/reference-case-screening-phi0.07}
    b: {store: records/reference-case-ablation-snapped-n-sub-8-phi0.07}
  - label: "calibrated hydrodynamic radius vs nominal (screening numerics, snapped w/d 1.833), φ̄ 0.07"
    a: {store: records/reference-case-screening-phi0.07}
    b: {store: records/reference-case-ablation-snapped-calibrated-radius-phi0.07}
  - label: "the paper's code's reach and velocity with the force counted once vs this solver's rule (screening, snapped w/d 1.833), φ̄ 0.07"
    a: {store: records/reference-case-screening-phi0.07}
    b: {store: records/reference-case-ablation-snapped-tclb-split-phi0.07}
  - label: "the paper's code's rule vs the same with the force counted once (screening, snapped w/d 1.833), φ̄ 0.07"
    a: {store: records/reference-case-ablation-snapped-tclb-split-phi0.07}
    b: {store: records/reference-case-ablation-snapped-tclb-mapping-phi0.07}
  - label: "ridge length 0.5 d vs 1 d (screening, snapped w/d 1.833), φ̄ 0.07"
    a: {store: records/reference-case-screening-phi0.07}
    b: {store: records/reference-case-ablation-ridge-length-0.5-phi0.07}
snapshots:
  - title: "This solver's sharing rule, φ̄ 0.07 (screening, snapped w/d 1.833): no clog"
    campaign: campaigns/reference-case/screening-phi0.07.yaml
    store: records/reference-case-screening-phi0.07
    trial: 0
    file: docs/reference-case/snapshots/screening-phi0.07-t0.nc
    note: >
      The same injection seed as the next figure's trial (seeds: point): the two differ only in
      the sharing rule.
  - title: "The paper's code's sharing rule, φ̄ 0.07 (screening, snapped w/d 1.833): clogged"
    campaign: campaigns/reference-case/ablation-snapped-tclb-mapping-phi0.07.yaml
    store: records/reference-case-ablation-snapped-tclb-mapping-phi0.07
    trial: 0
    file: docs/reference-case/snapshots/tclb-mapping-phi0.07-t0.nc
  - title: "This solver's sharing rule, φ̄ 0.14 (screening, snapped w/d 1.833): clogged"
    campaign: campaigns/reference-case/width-screening.yaml
    point: ["w_d=1.8"]
    store: records/reference-case-width-screening
    trial: 0
    file: docs/reference-case/snapshots/width-screening-w1.8-t0.nc
