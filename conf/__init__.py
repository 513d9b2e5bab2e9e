"""shepherd-run's Hydra configs (env/, agent/, experiment/), shipped inside the package."""

from pathlib import Path

#: The folder of config.yaml and its groups, wherever shepherd is installed.
CONF_DIR = Path(__file__).resolve().parent


def multi_args(preset: str) -> dict:
    """conf/agent/<preset>.yaml as `MultiShepherd.of`'s keyword arguments: every key but
    `kind` and `resolutions` (the benches and tests build the agents the presets ship)."""
    from omegaconf import OmegaConf

    values = OmegaConf.to_container(OmegaConf.load(CONF_DIR / "agent" / f"{preset}.yaml"))
    return {k: v for k, v in values.items() if k not in ("kind", "resolutions")}
