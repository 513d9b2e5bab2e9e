# @package _global_
# Tuning sb3's PPO on 8-creep WaterWorld with Optuna (issue 18: fair deep baselines), on
# tuning seeds 1000 and up. The search space follows RL Zoo's PPO sampler
# (rl_zoo3/hyperparams_opt.py), with the learning rate kept <= 1e-2 and rollouts <= 2,048
# steps. The objective is the reward rate over the run's last 25%, mean over the seeds. The
# winner is conf/agent/ppo_tuned.yaml; docs/reproduction.md has the budget.
#   shepherd-run -m experiment=search/tune_ppo      (pip install 'shepherd-rl[deep,tune]')
defaults:
  - override /agent: ppo
  - override /hydra/sweeper: shepherd_optuna  # Optuna's, resumable (hydra_plugins/shepherd_optuna)
  - override /hydra/sweeper/sampler: tpe

experiment:
  name: tune_ppo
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
      n_startup_trials: 4  # random trials before TPE models the space
    params:
      agent.learning_rate: tag(log, interval(1e-5, 1e-2))
      agent.gamma: choice(0.9, 0.95, 0.98, 0.99, 0.995, 0.999)
      agent.net_arch: choice([64, 64], [256, 256])
      agent.sb3_kwargs.n_steps: choice(64, 128, 256, 512, 1024, 2048)
      agent.sb3_kwargs.batch_size: choice(32, 64, 128, 256)
      agent.sb3_kwargs.n_epochs: choice(1, 5, 10, 20)
      agent.sb3_kwargs.ent_coef: tag(log, interval(1e-8, 0.1))
      agent.sb3_kwargs.clip_range: choice(0.1, 0.2, 0.3, 0.4)
      agent.sb3_kwargs.gae_lambda: choice(0.8, 0.9, 0.92, 0.95, 0.98, 0.99, 1.0)
      agent.sb3_kwargs.max_grad_norm: choice(0.3, 0.5, 0.6, 0.7, 0.8, 0.9, 1, 2, 5)
      agent.sb3_kwargs.vf_coef: interval(0.0, 1.0)
