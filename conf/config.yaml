# shepherd-run's config: `schema` is the structured config (shepherd/harness/schema.py) that checks
# every key; the groups below fill it. Override anything on the command line.
defaults:
  - schema
  - env: waterworld
  - agent: shepherd
  # the agent presets compositions may name (`preset: <name>`): every preset of conf/agent/,
  # each kind's own among them (shepherd.harness.kinds.KINDS); the tuning stages of
  # conf/agent/tuned/ are loaded by the experiments that start from them
  - /agent@presets.shepherd: shepherd
  - /agent@presets.multi_3_7_23: multi_3_7_23
  - /agent@presets.multi_tiled: multi_tiled
  - /agent@presets.multi_tiled_realtime: multi_tiled_realtime
  - /agent@presets.plain: plain
  - /agent@presets.random: random
  - /agent@presets.greedy: greedy
  - /agent@presets.scripted: scripted
  - /agent@presets.maze_shepherd: maze_shepherd
  - /agent@presets.maze_multi: maze_multi
  - /agent@presets.maze_multi_fine: maze_multi_fine
  - /agent@presets.monolithic: monolithic
  - /agent@presets.dqn: dqn
  - /agent@presets.dqn_tuned: dqn_tuned
  - /agent@presets.ppo_tuned: ppo_tuned
  - /agent@presets.ppo: ppo
  - /agent@presets.sac_her: sac_her
  - /agent@presets.dqn_maze: dqn_maze
  - /agent@presets.sac_her_realtime: sac_her_realtime
  - /agent@presets.dqn_maze_realtime: dqn_maze_realtime
  # this file's own keys (hydra:) before the experiment's, so that an experiment's
  # hydra.sweep.dir (a tune_* search's) wins over the default below
  - _self_
  - experiment: quick
  - tracking: none  # or tensorboard, mlflow (shepherd/harness/tracking.py)
  - override hydra/job_logging: shepherd
  - override hydra/hydra_logging: shepherd
  - override hydra/help: shepherd  # shepherd-run --help (cli/help.py lists the groups)

# Hydra writes nothing of its own in a single run: the results folder (`out`, default
# outputs/<experiment>) holds the resolved config in experiment.json. A multirun (-m) gives
# each job its own folder under hydra.sweep.dir (its results folder), with Hydra's .hydra/
# (config.yaml, overrides.yaml) and, if the job failed, error.log (its traceback).
hydra:
  output_subdir: ${shepherd_job_subdir:${hydra.mode}}
  run:
    dir: .
  sweep:
    dir: outputs/multirun/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
  job:
    chdir: false
