"""A test process reads each config file once: Hydra reads and parses every file of the
defaults list again in each compose (about 30% of a compose's 0.7 s, and the suite composes
hundreds of times). `install()` caches what Hydra's ConfigRepository.load_config gives for
a YAML file, keyed by the search path and the config path, kept while the file's bytes
stay the same, and hands each compose a deep copy (compose changes the config and the
defaults list it is given). Configs that are not files (the ConfigStore's schemas,
Hydra's own package) are read as Hydra reads them. tests/test_helpers.py checks that a
cached compose is Hydra's."""

import contextlib
import copy
import os

from hydra._internal.config_repository import ConfigRepository

#: Hydra's own (kept on the class, so that a second import of this module wraps it once)
_READ = ConfigRepository.__dict__.get("hydra_load_config", ConfigRepository.load_config)
ConfigRepository.hydra_load_config = _READ
_LOADED: dict = {}


def _file_of(repository, config_path: str) -> str | None:
    """The file a file:// source of the repository gives config_path from, else None."""
    for source in repository.sources:
        if source.is_config(config_path):  # the first source that has it, as Hydra's
            if source.scheme() != "file":
                return None
            name = source._normalize_file_name(config_path)
            return os.path.realpath(os.path.join(source.path, name))
    return None


def _load(repository, config_path: str):
    path = _file_of(repository, config_path)
    if path is None:
        return _READ(repository, config_path)
    with open(path, "rb") as file:  # its bytes: a rewrite within the clock's tick
        stamp = (path, file.read())  # keeps the mtime, and may keep the size
    key = (tuple((s.scheme(), s.path) for s in repository.sources), config_path)
    found = _LOADED.get(key)
    if found is None or found[0] != stamp:
        found = _LOADED[key] = (stamp, _READ(repository, config_path))
    return copy.deepcopy(found[1])  # its config and defaults list are changed by compose


def install() -> None:
    ConfigRepository.load_config = _load


@contextlib.contextmanager
def uncached():
    """Hydra's own reading for the block (the reference the cache is checked against)."""
    before = ConfigRepository.load_config
    ConfigRepository.load_config = _READ
    try:
        yield
    finally:
        ConfigRepository.load_config = before
