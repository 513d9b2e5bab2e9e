"""shepherd-run's Hydra configs (env/, agent/, experiment/), shipped inside the package."""

from pathlib import Path

#: The folder of config.yaml and its groups, wherever shepherd is installed.
CONF_DIR = Path(__file__).resolve().parent
