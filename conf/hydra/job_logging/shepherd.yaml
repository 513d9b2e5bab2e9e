# @package hydra.job_logging
# A job logs as Hydra does (conf/hydra/hydra_logging/shepherd.yaml), to the console only:
# shepherd prints its own lines, and a failed multirun job writes error.log in its folder
version: 1
formatters:
  simple:
    format: "[%(asctime)s][HYDRA] %(message)s"
handlers:
  console:
    class: logging.StreamHandler
    formatter: simple
    stream: ext://sys.stdout
root:
  level: WARNING
  handlers: [console]
loggers:
  hydra:
    level: INFO
  hydra_plugins:
    level: INFO
  optuna:  # a study's creation or loading (its own coloured handler is off)
    level: INFO
disable_existing_loggers: false
