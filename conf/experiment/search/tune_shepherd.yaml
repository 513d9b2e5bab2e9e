# @package _global_
# An example hyperparameter search with Optuna (pip install 'shepherd-rl[tune]'):
#   shepherd-run -m experiment=search/tune_shepherd
# Each trial is one job, a sweep of the `agent` group's Shepherd (N7, the tuned default)
# with the trial's values on tuning seeds 1000 and up; the job returns the objective (here
# the reward rate over the last 25% of the run, mean over the seeds) to the sweeper. The
# trials land in hydra.sweep.dir/<trial>/ (outputs/tune_shepherd/<n>), the study in
# study.db beside them (the same command resumes it), the best values in
# optimization_results.yaml.
defaults:
  - override /hydra/sweeper: shepherd_optuna  # Optuna's, resumable (hydra_plugins/shepherd_optuna)
  - override /hydra/sweeper/sampler: tpe

experiment:
  name: tune_shepherd
  compositions: []  # just `agent`, which the search varies
seeds: 2
first_seed: 1000
steps: 20000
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
    n_trials: 20
    n_jobs: 1
    # a failed trial (one line on the console, its error.log in its folder) is told to Optuna
    # as failed and the search goes on (the rate is per batch of n_jobs trials)
    max_failure_rate: 1.0
    sampler:
      seed: 0
    params:
      agent.alpha: interval(0.05, 0.6)
      agent.gamma: interval(0.5, 0.99)
      agent.epsilon: interval(0.0, 0.2)
      agent.red_weight: interval(-1.0, 0.0)
      agent.velocity_bins: choice(1, 3, 5)
