# @package _global_
# Issue 7, sample efficiency: Multi-Shepherd(3, 7, 23), the paper's plain reading, against
# sb3's DQN and PPO (the deep extra: pip install '.[deep]'), 10 seeds x 150,000 steps of
# 8-creep WaterWorld. The report gives the steps each needs to reach the Multi-Shepherd's
# reward rate at 50,000 steps (rate over the last 10,000 steps, mean over seeds).
experiment:
  name: paper_vs_deep
  compositions:
    # the plain reading as a Multi-Shepherd: what docs/reproduction.md reports
    - {preset: plain, kind: multi, resolutions: [3, 7, 23]}
    # the tuned defaults, beside them in the same figure and table
    - {name: multi_tuned, preset: multi_3_7_23}
    # their presets (conf/agent/dqn.yaml, ppo.yaml) with null learning rate and layers, the
    # kinds' defaults (the same values, written out there), as these runs were made
    - {kind: dqn, learning_rate: null, net_arch: null}
    - {kind: ppo, learning_rate: null, net_arch: null}
    # the winners of the Optuna searches tune_dqn and tune_ppo (conf/agent/dqn_tuned.yaml,
    # ppo_tuned.yaml; docs/reproduction.md has their budget)
    - {name: dqn_tuned, preset: dqn_tuned}
    - {name: ppo_tuned, preset: ppo_tuned}
  reach: {reference: multi_3_7_23, step: 50000, window: 10000}
seeds: 10
steps: 150000
