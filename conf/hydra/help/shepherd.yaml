# @package hydra.help
# `shepherd-run --help`: what it does, the groups to pick from (cli/help.py lists them from
# the config search path, leaving out the schemas the ConfigStore holds), examples.
# Hydra's own page: --hydra-help.
app_name: shepherd-run
header: ""
footer: ""
template: |-
  shepherd-run: run an experiment. Each composition (agent) of the experiment plays every
  seed; runs go to outputs/<experiment> (or out=...) as Parquet, one folder a run, and a
  rerun of the same command resumes where it stopped. Then it prints a summary table and
  writes the report (report=false: not). Any key can be overridden (key=value) or swept
  (-m key=a,b); an experiment is picked by its path under conf/experiment/.

  Config groups (group=option):

  $SHEPHERD_GROUPS

  Examples:
    shepherd-run                                       # experiment=quick, about a minute
    shepherd-run experiment=paper/paper_fig4 seeds=10 workers=2
    shepherd-run experiment=single agent=multi_3_7_23 steps=20000 tracking=tensorboard
    shepherd-run experiment=maze/maze_quick            # PointMaze (pip install 'shepherd-rl[maze]')
    shepherd-run -m experiment=search/tune_shepherd    # an Optuna search ('shepherd-rl[tune]')

  More: shepherd-run --cfg job (the composed config), --info defaults (where each value
  came from), --hydra-help (Hydra's own flags); conf/README.md lists the experiments.
