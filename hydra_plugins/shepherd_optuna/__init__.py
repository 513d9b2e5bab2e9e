"""shepherd's Hydra sweeper plugin: Optuna's, with a study that resumes (study_sweeper.py)."""
