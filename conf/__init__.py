"""shepherd-run's Hydra configs (env/, agent/, experiment/), shipped inside the package."""

import functools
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
    paths = sorted((CONF_DIR / "experiment").rglob("*.yaml"))
    return dict(_recorded_names(tuple((p, p.read_text()) for p in paths)))


@functools.cache
def _recorded_names(files: tuple) -> tuple:
    """((choice, recorded name), ...) of these (path, text) files: every shepherd-run
    reads them, and a YAML parse of them all costs a second (cached by their text: a
    rewrite within the clock's tick keeps a file's mtime)."""
    import yaml

    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # libyaml's when pyyaml has it
    found = []
    for path, text in files:
        choice = path.relative_to(CONF_DIR / "experiment").with_suffix("").as_posix()
        experiment = (yaml.load(text, Loader=loader) or {}).get("experiment") or {}
        found.append((choice, experiment.get("name", choice)))
    return tuple(found)


def experiment_choice(name: str) -> str | None:
    """The `experiment=` choice of the shipped experiment that records `name` (an old flat
    name such as "maze_umaze" gives "maze/maze_umaze"), None if none does."""
    return next((c for c, recorded in experiment_choices().items() if recorded == name), None)
