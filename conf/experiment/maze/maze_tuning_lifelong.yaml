# @package _global_
# Issue 28: the levers on the lifelong protocol (goals per 1,000 steps, a reached goal
# re-drawn at once), where reaching fast counts and stopping does not: replay, cell
# decisions. UMaze, 30,000 steps, tuning seeds 1000-1015.
defaults:
  - override /env: pointmaze_lifelong
experiment:
  name: maze_tuning_lifelong
  reach: {goals: 5.0, window: 5000}
  compositions:
    - {preset: maze_multi, name: multi_5_10}
    - {preset: maze_multi, name: r4, replay: 4}
    - {preset: maze_multi, name: r16, replay: 16}
    - {preset: maze_multi, name: cell, hold: 20, hold_until: cell, hold_unit: 10}
seeds: 16
first_seed: 1000
steps: 30000
