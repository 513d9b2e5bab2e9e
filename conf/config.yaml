# shepherd-run's config: `schema` is the structured config (shepherd/harness/config.py) that checks
# every key; the groups below fill it. Override anything on the command line.
defaults:
  - schema
  - env: waterworld
  - agent: shepherd
  - experiment: quick
  - _self_
  - override hydra/job_logging: disabled
  - override hydra/hydra_logging: disabled

# Hydra writes nothing of its own in a single run: the results folder (`out`, default
# outputs/<experiment>) holds the resolved config in experiment.json. A multirun (-m) gives
# each job its own folder under hydra.sweep.dir.
hydra:
  output_subdir: null
  run:
    dir: .
  sweep:
    dir: outputs/multirun/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
  job:
    chdir: false
