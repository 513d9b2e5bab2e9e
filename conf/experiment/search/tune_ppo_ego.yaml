# @package _global_
# Tuning sb3's PPO on 8-creep WaterWorld's egocentric observation (agent.observation,
# shepherd/agents/egocentric.py) with Optuna, on tuning seeds 1000 and up. tune_ppo's
# 30,000-step trials all scored within noise of random (docs/reproduction.md), so these
# are as long as the comparison itself: 2 seeds x 150,000 steps a trial. The space is what
# a practitioner tunes for PPO (RL Zoo's sampler, rl_zoo3/hyperparams_opt.py): rollout
# length, minibatch, epochs, entropy bonus, clip range, GAE lambda, learning rate, gamma,
# net width. The objective is the run's total reward (the report's mean reward), mean
# over the seeds. At ppo_ego's measured cost (paper_vs_deep_ego: 2.5 ms of agent CPU a
# step, 6-7 min a run on an idle core), about 13 core-minutes a trial: 40 trials, about
# 9 core-hours (more epochs or wider nets cost more). The study accumulates in results/
# (below), one sitting after another.
#   shepherd-run -m experiment=search/tune_ppo_ego     (pip install 'shepherd-rl[deep,tune]')
#   add agent.observation=egocentric_velocity to search with the creeps' velocities
defaults:
  - override /agent: ppo
  - override /hydra/sweeper: shepherd_optuna  # Optuna's, resumable (hydra_plugins/shepherd_optuna)
  - override /hydra/sweeper/sampler: tpe

agent:
  observation: egocentric
experiment:
  name: tune_ppo_ego
  compositions: []  # just `agent`, which the search varies
seeds: 2
first_seed: 1000
steps: 150000
batch_size: 1  # each seed its own batch, so both cores train
report: false
objective:
  metric: reward

hydra:
  sweep:
    dir: outputs/${experiment.name}  # fixed, so that the same command resumes the study
  sweeper:
    direction: maximize
    # the study is kept in the repository (results/README.md), beside the reference runs,
    # so a search too long for one sitting accumulates from one checkout to the next: the
    # same command resumes it on any machine. The trials' runs stay in the sweep folder.
    # optuna.load_study(study_name=..., storage=...) or optuna-dashboard reads it
    storage: sqlite:///results/${experiment.name}/study.db
    study_name: ${experiment.name}
    n_trials: 40
    n_jobs: 1
    max_failure_rate: 1.0  # a failed trial is told to Optuna as failed; the search goes on
    # successive halving by the median, as RL Zoo prunes: every report_every steps the
    # trial's first seed reports its reward so far, and once 5 trials have finished, a
    # trial below the median of theirs at the same step past the first third of the run
    # (the exploration schedule) stops there, told PRUNED; its other seed does not run
    report_every: 10000
    pruner:
      _target_: optuna.pruners.MedianPruner
      n_startup_trials: 5
      n_warmup_steps: 50000
    sampler:
      seed: 0
      n_startup_trials: 10  # random trials before TPE models the space
    params:
      agent.learning_rate: tag(log, interval(1e-5, 1e-3))
      agent.gamma: choice(0.95, 0.98, 0.99, 0.995)
      agent.net_arch: choice([64, 64], [128, 128], [256, 256])
      agent.sb3_kwargs.n_steps: choice(256, 512, 1024, 2048)
      agent.sb3_kwargs.batch_size: choice(32, 64, 128, 256)
      agent.sb3_kwargs.n_epochs: choice(3, 5, 10, 20)
      agent.sb3_kwargs.ent_coef: tag(log, interval(1e-6, 0.05))
      agent.sb3_kwargs.clip_range: choice(0.1, 0.2, 0.3)
      agent.sb3_kwargs.gae_lambda: choice(0.9, 0.95, 0.98)
