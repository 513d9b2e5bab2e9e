"""A test process composes faster than Hydra alone, with Hydra's results.

- Each config file is read once: Hydra reads and parses every file of the defaults list
  again in each compose (about 30% of a compose's 0.7 s, and the suite composes hundreds
  of times). `install()` caches what Hydra's ConfigRepository.load_config gives for a YAML
  file, keyed by the search path and the config path, kept while the file's bytes stay
  the same, and hands each compose a fresh copy (compose changes the config and the
  defaults list it is given). Configs that are not files (the ConfigStore's schemas,
  Hydra's own package) are read as Hydra reads them.
- For every node of the defaults tree Hydra builds a map of the known group choices
  (`_create_interpolation_map`, a new OmegaConf config each time: about a third of a
  compose), which only a node with an entry such as `- b: ${a}` reads; `install()` builds
  it only for such a node.

tests/test_helpers.py checks that a compose so made is Hydra's, with and without an
interpolated entry.
"""

import contextlib
import os
import pickle

from hydra._internal import defaults_list
from hydra._internal.config_repository import ConfigRepository

#: Hydra's own (kept on the class or module, so a second import of this module wraps once)
_READ = ConfigRepository.__dict__.get("hydra_load_config", ConfigRepository.load_config)
ConfigRepository.hydra_load_config = _READ
_MAP = getattr(defaults_list, "hydra_interpolation_map", defaults_list._create_interpolation_map)
defaults_list.hydra_interpolation_map = _MAP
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
        found = _LOADED[key] = (stamp, pickle.dumps(_READ(repository, config_path)))
    # a fresh copy, as compose changes it: unpickling takes a fifth of deepcopy's time
    return pickle.loads(found[1])


def _interpolation_map(overrides, defaults, self_added):
    """Hydra's map of known choices for a node whose defaults interpolate; else None,
    which Hydra never reads (it resolves only the entries that interpolate)."""
    if any(entry.is_interpolation() for entry in defaults):
        return _MAP(overrides, defaults, self_added)
    return None


def install() -> None:
    ConfigRepository.load_config = _load
    defaults_list._create_interpolation_map = _interpolation_map


@contextlib.contextmanager
def uncached():
    """Hydra's own compose for the block (the reference the shortcuts are checked against)."""
    before = ConfigRepository.load_config, defaults_list._create_interpolation_map
    ConfigRepository.load_config, defaults_list._create_interpolation_map = _READ, _MAP
    try:
        yield
    finally:
        ConfigRepository.load_config, defaults_list._create_interpolation_map = before
