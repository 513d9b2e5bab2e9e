# @package _global_
# Tuning sb3's DQN on 8-creep WaterWorld's egocentric observation (agent.observation,
# shepherd/agents/egocentric.py) with Optuna, on tuning seeds 1000 and up. tune_dqn's
# 30,000-step trials all scored within noise of random (docs/reproduction.md), so these
# are as long as the comparison itself: 2 seeds x 150,000 steps a trial. The space is what
# a practitioner tunes for DQN (RL Zoo's sampler, rl_zoo3/hyperparams_opt.py, without the
# values a 150,000-step life cannot use): learning rate, net width, replay buffer and
# batch, the exploration schedule, target updates, when learning starts, train frequency.
# The objective is the run's total reward (the report's mean reward), mean over the seeds.
# At dqn_ego's measured cost (paper_vs_deep_ego: 2.6 ms of agent CPU a step, 6-7 min a
# run on an idle core), about 13 core-minutes a trial: 40 trials, about 9 core-hours;
# a trial that trains on every step (train_freq 1) with batches of 256 costs several
# times that. The study accumulates in results/ (below), one sitting after another.
#   shepherd-run -m experiment=search/tune_dqn_ego     (pip install 'shepherd-rl[deep,tune]')
#   add agent.observation=egocentric_velocity to search with the creeps' velocities
defaults:
  - override /agent: dqn
  - override /hydra/sweeper: shepherd_optuna  # Optuna's, resumable (hydra_plugins/shepherd_optuna)
  - override /hydra/sweeper/sampler: tpe

agent:
  observation: egocentric
experiment:
  name: tune_dqn_ego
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
      agent.learning_rate: tag(log, interval(1e-5, 3e-3))
      agent.gamma: choice(0.95, 0.98, 0.99, 0.995)
      agent.net_arch: choice([64, 64], [128, 128], [256, 256])
      agent.epsilon: choice(0.01, 0.02, 0.05, 0.1)  # exploration_final_eps
      agent.sb3_kwargs.exploration_fraction: interval(0.05, 0.3)
      agent.sb3_kwargs.buffer_size: choice(10000, 50000, 150000)
      agent.sb3_kwargs.batch_size: choice(32, 64, 128, 256)
      agent.sb3_kwargs.learning_starts: choice(1000, 5000, 10000)
      agent.sb3_kwargs.target_update_interval: choice(250, 1000, 2500, 5000)
      agent.sb3_kwargs.train_freq: choice(1, 4, 8)
