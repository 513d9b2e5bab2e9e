# @package _global_
# Which Shepherds push away from red creeps (docs/tuning.md): the tuned Multi-Shepherd
# (3, 7, 23) with one red weight per resolution, weighted and lexicographic; seeds
# 1000-1003, 150,000 steps (the report's first third is the 50,000-step budget).
defaults:
  - override /agent: tuned/multi_velocity
experiment:
  name: tuning_reds
  compositions:
    - {name: all_r025}
    - {name: fine_r025, red_weights: [0, 0, -0.25]}
    - {name: fine_r015, red_weights: [0, 0, -0.15]}
    - {name: fine_r035, red_weights: [0, 0, -0.35]}
    - {name: fine_r05, red_weights: [0, 0, -0.5]}
    - {name: none_r0, red_weights: [0, 0, 0]}
    - {name: mid_r025, red_weights: [0, -0.25, -0.25]}
    - {name: fine_r025_p05, red_weights: [0, 0, -0.25], priorities: [0.5, 0.5, 1.0]}
    - {name: fine_r025_g9, red_weights: [0, 0, -0.25], gamma: 0.9}
    - {name: fine_r025_lex006, red_weights: [0, 0, -0.25], mode: lexicographic, tolerance: 0.006}
    - {name: fine_r025_lex01, red_weights: [0, 0, -0.25], mode: lexicographic, tolerance: 0.01}
    - {name: fine_r025_lex015, red_weights: [0, 0, -0.25], mode: lexicographic, tolerance: 0.015}
    - {name: fine_r025_lex02, red_weights: [0, 0, -0.25], mode: lexicographic, tolerance: 0.02}
    - {name: all_r025_lex01, mode: lexicographic, tolerance: 0.01}
seeds: 4
first_seed: 1000
steps: 150000
