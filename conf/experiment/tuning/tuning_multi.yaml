# @package _global_
# Tuning the Multi-Shepherd(3, 7, 23) from the plain reading, on seeds 1000-1003 (disjoint
# from the reported 0-99): exploration, learning rate, discount, target, creep weights,
# priorities, combination mode, velocity bins, initial value and shared Ids (docs/tuning.md).
defaults:
  - override /agent: plain
experiment:
  name: tuning_multi
  compositions:
    - {name: base, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0]}
    - {name: eps01, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0], epsilon: 0.01}
    - {name: eps0, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0], epsilon: 0.0}
    - {name: a1, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0], alpha: 0.1}
    - {name: a4, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0], alpha: 0.4}
    - {name: g95, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0], gamma: 0.95}
    - {name: g8, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0], gamma: 0.8}
    - {name: mean, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0], target: mean}
    - {name: comb, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0], target: combined}
    - {name: red05, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0], red_weight: -0.5}
    - {name: red2, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0], red_weight: -2.0}
    - {name: p_mid, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 1.0, 0.5]}
    - {name: p_eq, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3}
    - {name: lex, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [1.0, 2.0, 3.0], mode: lexicographic, tolerance: 0.01}
    - {name: v5, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 5, priorities: [0.25, 0.5, 1.0]}
    - {name: qi05, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0], q_init: 0.5}
    - {name: red0, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0], red_weight: 0.0}
    - {name: red025, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0], red_weight: -0.25}
    - {name: red05_pmid, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 1.0, 0.5], red_weight: -0.5}
    - {name: red05_g95, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0], red_weight: -0.5, gamma: 0.95}
    - {name: red05_eps01, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 0.5, 1.0], red_weight: -0.5, epsilon: 0.01}
    - {name: red025_pmid, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 1.0, 0.5], red_weight: -0.25}
    - {name: N7_red05, kind: shepherd, resolutions: [7], velocity_bins: 3, red_weight: -0.5}
    - {name: N7_red0, kind: shepherd, resolutions: [7], velocity_bins: 3, red_weight: 0.0}
    - {name: r015_pmid, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 1.0, 0.5], red_weight: -0.15}
    - {name: r035_pmid, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 1.0, 0.5], red_weight: -0.35}
    - {name: r025_p515, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.5, 1.0, 0.5], red_weight: -0.25}
    - {name: r025_p25125, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 1.0, 0.25], red_weight: -0.25}
    - {name: r025_pmid_g95, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 1.0, 0.5], red_weight: -0.25, gamma: 0.95}
    - {name: r025_pmid_lex, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [1.0, 3.0, 2.0], red_weight: -0.25, mode: lexicographic, tolerance: 0.01}
    - {name: r025_pmid_shared, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 1.0, 0.5], red_weight: -0.25, shared: true}
    - {name: r025_pmid_eps02, preset: plain, kind: multi, resolutions: [3, 7, 23], velocity_bins: 3, priorities: [0.25, 1.0, 0.5], red_weight: -0.25, epsilon: 0.02}
seeds: 4
first_seed: 1000
steps: 50000
