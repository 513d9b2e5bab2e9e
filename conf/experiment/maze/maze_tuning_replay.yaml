# @package _global_
# Issue 28: experience replay (agent.replay, shepherd/agents/replay.py) on maze_multi,
# UMaze episodic, 30,000 steps, tuning seeds 1000-1015, as maze_tuning_stop.
defaults:
  - override /env: pointmaze
experiment:
  name: maze_tuning_replay
  reach: {success: 0.5, window: 5000}
  compositions:
    - {preset: maze_multi, name: multi_5_10}
    - {preset: maze_multi, name: r4, replay: 4}
    - {preset: maze_multi, name: r16, replay: 16}
    - {preset: maze_multi, name: r64, replay: 64}
    - {preset: maze_multi, name: r16_e0, replay: 16, epsilon: 0.0}
seeds: 16
first_seed: 1000
steps: 30000
