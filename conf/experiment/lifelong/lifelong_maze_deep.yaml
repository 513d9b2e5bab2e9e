# @package _global_
# lifelong_maze's SAC+HER alone (its goals move at step 20,000), the same runs (same spec,
# same hashes) kept in results/ so that its 10 seeds accumulate over sittings: about 80
# agent core-seconds per 1,000 steps, close to an hour a run on one core.
defaults:
  - /experiment/lifelong/lifelong_maze
  - _self_
experiment:
  name: lifelong_maze_deep
  compositions:
    - {preset: sac_her, name: sac_her}
