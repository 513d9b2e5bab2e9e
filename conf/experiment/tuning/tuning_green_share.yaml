# @package _global_
# Red weights that scale with the board's share of green creeps (red_scale green_share):
# a board full of reds pushes less, so the player goes through them to its last greens
# (docs/tuning.md). The Multi-Shepherd defaults of tuning_reds/tuning_lex otherwise; seeds
# 1000-1003, 150,000 steps.
defaults:
  - override /agent: tuned/multi_reds
experiment:
  name: tuning_green_share
  compositions:
    - {name: fixed_r025}
    - {name: share_r05, red_scale: green_share, red_weights: [0, 0, -0.5]}
    - {name: share_r1, red_scale: green_share, red_weights: [0, 0, -1]}
    - {name: share_r15, red_scale: green_share, red_weights: [0, 0, -1.5]}
    - {name: share_r2, red_scale: green_share, red_weights: [0, 0, -2]}
    - {name: share_r1_all, red_scale: green_share, red_weights: [-1, -1, -1]}
    - {name: share_r1_mid, red_scale: green_share, red_weights: [0, -1, -1]}
    - {name: share_r1_tol015, red_scale: green_share, red_weights: [0, 0, -1], tolerance: 0.015}
    - {name: share_r1_weighted, red_scale: green_share, red_weights: [0, 0, -1], mode: weighted}
    # around the winner, share_r1
    - {name: share_r1_a3, red_scale: green_share, red_weights: [0, 0, -1], alpha: 0.3}
    - {name: share_r1_g75, red_scale: green_share, red_weights: [0, 0, -1], gamma: 0.75}
    - {name: share_r1_eps02, red_scale: green_share, red_weights: [0, 0, -1], epsilon: 0.02}
    - {name: share_r1_e7, red_scale: green_share, red_weights: [0, 0, -1], velocity_bins: 7,
       velocity_edges: [-100, -36, -12, 12, 36, 100]}
    - {name: share_r1_e60, red_scale: green_share, red_weights: [0, 0, -1],
       velocity_edges: [-60, -20, 20, 60]}
    - {name: share_r1_a3_eps02, red_scale: green_share, red_weights: [0, 0, -1], alpha: 0.3,
       epsilon: 0.02}
    - {name: share_r1_n3_second, red_scale: green_share, red_weights: [0, 0, -1],
       priorities: [0.5, 0.25, 1.0]}
    - {name: share_r1_tol006, red_scale: green_share, red_weights: [0, 0, -1], tolerance: 0.006}
seeds: 4
first_seed: 1000
steps: 150000
