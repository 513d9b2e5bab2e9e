# @package _global_
# Tuning the Multi-Shepherd(3, 7, 23) from the plain reading, on seeds 1000-1003 (disjoint
# from the reported 0-99): exploration, learning rate, discount, target, creep weights,
# priorities, combination mode, velocity bins, initial value and shared Ids (docs/tuning.md).
defaults:
  - override /agent: plain
experiment:
  name: tuning_multi
  compositions:
    - {name: base, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0]}
    - {name: eps01, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0], epsilon: 0.01}
    - {name: eps0, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0], epsilon: 0.0}
    - {name: a1, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0], alpha: 0.1}
    - {name: a4, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0], alpha: 0.4}
    - {name: g95, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0], gamma: 0.95}
    - {name: g8, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0], gamma: 0.8}
    - {name: mean, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0], target: mean}
    - {name: comb, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0], target: combined}
    - {name: red05, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0], red_weight: -0.5}
    - {name: red2, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0], red_weight: -2.0}
    - {name: p_mid, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 1.0, 0.5]}
    - {name: p_eq, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3}
    - {name: lex, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [1.0, 2.0, 3.0], mode: lexicographic, tolerance: 0.01}
    - {name: v5, kind: multi, resolutions: [3, 7, 23], velocity_bins: 5, priorities: [0.25, 0.5, 1.0]}
    - {name: qi05, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0], q_init: 0.5}
    - {name: red0, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0], red_weight: 0.0}
    - {name: red025, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0], red_weight: -0.25}
    - {name: red05_pmid, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 1.0, 0.5], red_weight: -0.5}
    - {name: red05_g95, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0], red_weight: -0.5, gamma: 0.95}
    - {name: red05_eps01, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0], red_weight: -0.5, epsilon: 0.01}
    - {name: red025_pmid, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 1.0, 0.5], red_weight: -0.25}
    - {name: N7_red05, kind: shepherd, resolutions: [7], velocity_bins: 3, red_weight: -0.5}
    - {name: N7_red0, kind: shepherd, resolutions: [7], velocity_bins: 3, red_weight: 0.0}
    - {name: r015_pmid, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 1.0, 0.5], red_weight: -0.15}
    - {name: r035_pmid, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 1.0, 0.5], red_weight: -0.35}
    - {name: r025_p515, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.5, 1.0, 0.5], red_weight: -0.25}
    - {name: r025_p25125, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 1.0, 0.25], red_weight: -0.25}
    - {name: r025_pmid_g95, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 1.0, 0.5], red_weight: -0.25, gamma: 0.95}
    - {name: r025_pmid_lex, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [1.0, 3.0, 2.0], red_weight: -0.25, mode: lexicographic, tolerance: 0.01}
    - {name: r025_pmid_shared, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 1.0, 0.5], red_weight: -0.25, shared: true}
    - {name: r025_pmid_eps02, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 1.0, 0.5], red_weight: -0.25, epsilon: 0.02}
seeds: 4
first_seed: 1000
steps: 50000
