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


def experiment_choices() -> dict[str, str]:
    """{`experiment=` choice: the name the experiment records} for every
    conf/experiment/**/*.yaml, e.g. "maze/maze_umaze": "maze_umaze". The recorded name
    (`experiment.name`, the results folder outputs/<name>) is each experiment's name from
    before conf/experiment/ had subfolders, also where its file was renamed."""
    import yaml

    found = {}
    for path in sorted((CONF_DIR / "experiment").rglob("*.yaml")):
        choice = path.relative_to(CONF_DIR / "experiment").with_suffix("").as_posix()
        experiment = (yaml.safe_load(path.read_text()) or {}).get("experiment") or {}
        found[choice] = experiment.get("name", choice)
    return found


def experiment_choice(name: str) -> str | None:
    """The `experiment=` choice of the shipped experiment that records `name` (an old flat
    name such as "maze_umaze" gives "maze/maze_umaze"), None if none does."""
    return next((c for c, recorded in experiment_choices().items() if recorded == name), None)
