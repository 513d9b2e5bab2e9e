# @package _global_
# paper_vs_deep with the deep agents on the egocentric observation (agent.observation,
# shepherd/agents/egocentric.py: the player's position and velocity, then each creep's kind
# and offset from the player, nearest first, scaled by the board; no VecNormalize), at
# their defaults (conf/agent/dqn.yaml, ppo.yaml), beside the same two Multi-Shepherds on
# the same 10 seeds x 150,000 steps of 8-creep WaterWorld, so each deep run compares seed
# for seed with its raw-observation twin there.
experiment:
  name: paper_vs_deep_ego
  compositions:
    - {preset: plain, kind: multi, resolutions: [3, 7, 23]}
    - {name: multi_tuned, preset: multi_3_7_23}
    - {name: dqn_ego, kind: dqn, observation: egocentric}
    - {name: ppo_ego, kind: ppo, observation: egocentric}
    # and each creep's velocity, estimated from its last move
    - {name: dqn_ego_velocity, kind: dqn, observation: egocentric_velocity}
    - {name: ppo_ego_velocity, kind: ppo, observation: egocentric_velocity}
  reach: {reference: multi_3_7_23, step: 50000, window: 10000}
seeds: 10
steps: 150000
