# @package _global_
# Issue 7, sample efficiency: Multi-Shepherd(3, 7, 23), the paper's plain reading, against
# sb3's DQN and PPO (the deep extra: pip install '.[deep]'), 10 seeds x 150,000 steps of
# 8-creep WaterWorld. The report gives the steps each needs to reach the Multi-Shepherd's
# reward rate at 50,000 steps (rate over the last 10,000 steps, mean over seeds).
experiment:
  name: paper_vs_deep
  compositions:
    # the plain reading (agent=plain's values), pinned: what docs/reproduction.md reports
    - {kind: multi, resolutions: [3, 7, 23], priorities: null, gamma: 0.9, red_weight: -1.0,
       velocity_bins: 1, shared: false}
    # the tuned defaults, beside them in the same figure and table
    - {name: multi_tuned, kind: multi, resolutions: [3, 7, 23], priorities: [0.25, 0.5, 1.0],
       velocity_bins: 5, velocity_edges: [-36, -12, 12, 36],
       red_weights: [0, 0, -1], red_scale: green_share,
       mode: lexicographic, tolerance: 0.01, alpha: 0.3}
    - {kind: dqn, gamma: 0.99}
    - {kind: ppo, gamma: 0.99}
  reach: {reference: multi_3_7_23, step: 50000, window: 10000}
seeds: 10
steps: 150000
