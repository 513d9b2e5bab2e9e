# @package _global_
# lifelong_flip and lifelong_add at a small size (CI runs it, ~1 minute): a swap at step
# 2,000 of 4,000 and N23 added silent or fresh at 2,000, 2 seeds.
env:
  events:
    - {step: 2000, swap: true}
experiment:
  name: lifelong_quick
  compositions:
    - {name: multi_given, preset: multi_3_7_23}
    - {name: multi_told, preset: multi_3_7_23, events: [{step: 2000, swap: true}]}
    - {name: multi_learned, preset: multi_3_7_23, weights: learned}
    - {name: silent_n23, preset: multi_3_7_23, weights: learned, resolutions: [3, 7],
       priorities: [0.25, 0.5], red_weights: [0, 0],
       events: [{step: 2000, add: 23, priority: 1.0, red_weight: -1, silent: true}]}
seeds: 2
steps: 4000
