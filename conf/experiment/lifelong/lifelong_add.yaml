# @package _global_
# A Multi-Shepherd that gets N23 at step 25,000 of 50,000 (docs/lifelong.md): Multi(3, 7)
# with the tuned defaults, then N23 added with the priority and red weight it has in
# multi_3_7_23 (1.0, -1), either silent (it has learned from every transition since step
# 0, unheard) or fresh (it starts learning at 25,000); against multi_3_7_23 with N23 from
# the start and Multi(3, 7) that never gets it. 100 seeds.
experiment:
  name: lifelong_add
  compositions:
    - {name: from_start, preset: multi_3_7_23}
    - {name: silent_n23, preset: multi_3_7_23, resolutions: [3, 7], priorities: [0.25, 0.5],
       red_weights: [0, 0], events: [{step: 25000, add: 23, priority: 1.0, red_weight: -1,
       silent: true}]}
    - {name: fresh_n23, preset: multi_3_7_23, resolutions: [3, 7], priorities: [0.25, 0.5],
       red_weights: [0, 0], events: [{step: 25000, add: 23, priority: 1.0, red_weight: -1}]}
    - {name: multi_3_7, preset: multi_3_7_23, resolutions: [3, 7], priorities: [0.25, 0.5],
       red_weights: [0, 0]}
seeds: 100
steps: 50000
