# @package hydra.hydra_logging
# Hydra's own messages (a multirun's jobs and their overrides, a sweeper's study and best
# values) on stdout; other libraries' INFO chatter (e.g. alembic's plugin set-up, imported
# by optuna) stays quiet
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
