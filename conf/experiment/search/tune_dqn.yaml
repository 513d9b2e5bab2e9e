# @package _global_
# Tuning sb3's DQN on 8-creep WaterWorld with Optuna (issue 18: fair deep baselines), on
# tuning seeds 1000 and up. The search space follows RL Zoo's DQN sampler
# (rl_zoo3/hyperparams_opt.py), narrowed where its range would spend this budget on runs
# that cannot learn in 30,000 steps (learning rate <= 1e-2; target updates, learning starts
# and train frequencies up to 5,000, 5,000 and 16 steps; gradient steps 1 or one per
# collected step). The objective is the reward rate over the run's last 25%, mean over the
# seeds. The winner is conf/agent/dqn_tuned.yaml; docs/reproduction.md has the budget.
#   shepherd-run -m experiment=search/tune_dqn      (pip install 'shepherd-rl[deep,tune]')
defaults:
  - override /agent: dqn
  - override /hydra/sweeper: shepherd_optuna  # Optuna's, resumable (hydra_plugins/shepherd_optuna)
  - override /hydra/sweeper/sampler: tpe

experiment:
  name: tune_dqn
  compositions: []  # just `agent`, which the search varies
seeds: 2
first_seed: 1000
steps: 30000
batch_size: 1  # each seed its own batch, so both cores train
report: false
objective:
  metric: final_rate
  window: 0.25

hydra:
  sweep:
    dir: outputs/${experiment.name}  # fixed, so that the same command resumes the study
  sweeper:
    direction: maximize
    # the study in the sweep folder: a stopped search resumes with the same command, and
    # optuna.load_study(study_name=..., storage=...) or optuna-dashboard reads it
    storage: sqlite:///${hydra.sweep.dir}/study.db
    study_name: ${experiment.name}
    n_trials: 8
    n_jobs: 1
    max_failure_rate: 1.0  # a failed trial is told to Optuna as failed; the search goes on
    sampler:
      seed: 0
      n_startup_trials: 8  # all 8 trials are random: the budget here (docs/reproduction.md)
    params:
      agent.learning_rate: tag(log, interval(1e-5, 1e-2))
      agent.gamma: choice(0.9, 0.95, 0.98, 0.99, 0.995, 0.999)
      agent.epsilon: interval(0.0, 0.2)  # exploration_final_eps
      agent.net_arch: choice([64], [64, 64], [256, 256])
      agent.sb3_kwargs.batch_size: choice(16, 32, 64, 128, 256, 512)
      agent.sb3_kwargs.buffer_size: choice(10000, 50000, 100000)
      agent.sb3_kwargs.exploration_fraction: interval(0.0, 0.5)
      agent.sb3_kwargs.target_update_interval: choice(1, 250, 1000, 5000)
      agent.sb3_kwargs.learning_starts: choice(0, 1000, 5000)
      agent.sb3_kwargs.train_freq: choice(1, 4, 8, 16)
      agent.sb3_kwargs.gradient_steps: choice(1, -1)
