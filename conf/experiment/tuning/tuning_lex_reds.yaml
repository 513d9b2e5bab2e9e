# @package _global_
# Was tuning_lex.yaml; still named tuning_lex (results in outputs/tuning_lex).
# Around the winner of tuning_reds (red weights 0 / 0 / -0.25, lexicographic, tolerance
# 0.01): exploration, learning rate, discount, velocity edges; seeds 1000-1003, 150,000
# steps (docs/tuning.md).
defaults:
  - override /agent: tuned/multi_reds
experiment:
  name: tuning_lex
  compositions:
    - {name: lex01}
    - {name: lex01_eps02, epsilon: 0.02}
    - {name: lex01_a1, alpha: 0.1}
    - {name: lex01_a3, alpha: 0.3}
    - {name: lex01_g85, gamma: 0.85}
    - {name: lex01_g75, gamma: 0.75}
    - {name: lex015_g75, gamma: 0.75, tolerance: 0.015}
    - {name: lex01_g7, gamma: 0.7}
    - {name: lex006_g7, gamma: 0.7, tolerance: 0.006}
    - {name: lex01_e7, velocity_bins: 7, velocity_edges: [-100, -36, -12, 12, 36, 100]}
seeds: 4
first_seed: 1000
steps: 150000
