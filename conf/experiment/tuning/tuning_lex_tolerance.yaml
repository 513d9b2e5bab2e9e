# @package _global_
# Was tuning_lexicographic.yaml; still named so (results in outputs/tuning_lexicographic).
# The tuned Multi-Shepherd combined lexicographically: N23 (the highest priority) decides,
# N7 then N3 break its near-ties within `tolerance` (field units); seeds 1000-1003,
# 50,000 steps (docs/tuning.md). For the long budget: steps=150000.
defaults:
  - override /agent: tuned/multi_velocity
experiment:
  name: tuning_lexicographic
  compositions:
    - {name: weighted}
    - {name: lex001, mode: lexicographic, tolerance: 0.001}
    - {name: lex003, mode: lexicographic, tolerance: 0.003}
    - {name: lex006, mode: lexicographic, tolerance: 0.006}
    - {name: lex01, mode: lexicographic, tolerance: 0.01}
    - {name: lex015, mode: lexicographic, tolerance: 0.015}
    - {name: lex03, mode: lexicographic, tolerance: 0.03}
    - {name: lex1, mode: lexicographic, tolerance: 0.1}
    - {name: lex01_equal, mode: lexicographic, tolerance: 0.01, priorities: [1, 1, 1]}
seeds: 4
first_seed: 1000
steps: 50000
