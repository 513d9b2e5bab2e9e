# Each run as an MLflow run, live (the report as artifacts), in a SQLite store
# <out>/mlruns/mlflow.db by default (pip install 'shepherd-rl[mlflow]'):
#   mlflow ui --backend-store-uri sqlite:///<that file>
defaults:
  - schema
  - _self_
backend: mlflow
