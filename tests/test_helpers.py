"""The tests' own shortcuts: helpers.composed applies value overrides to a cached
composition of the group choices, and tests/hydra_cache reads each config file once a
process; both must give exactly Hydra's compose."""

import os

import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from tests.helpers import CONF, EVERY_CONFIG, HAVE_OPTUNA, _composed
from tests.hydra_cache import uncached


def hydras(overrides: tuple):
    """Hydra's own composition of `overrides`, or the error it raises (type and text),
    every file read from disk."""
    try:
        with uncached(), initialize_config_dir(config_dir=CONF, version_base="1.3"):
            cfg = compose(config_name="config", overrides=list(overrides))
        return OmegaConf.to_container(cfg, resolve=True)
    except Exception as error:  # the shortcut must fail as Hydra does
        return type(error), str(error), str(error.__cause__)


def shortcut(overrides: tuple):
    try:
        return _composed(overrides)
    except Exception as error:
        return type(error), str(error), str(error.__cause__)


@pytest.mark.parametrize(
    "overrides",
    [
        # a value over a group choice, after it in the line: the experiment's value loses
        ("steps=77", "experiment=maze/maze_umaze", "agent.tilings=2"),
        # append and delete
        ("agent=dqn", "+agent.sb3_kwargs={gamma: 0.9}", "~experiment.reach"),
        # a list of dicts, and Hydra's refusals of a bad type and an unknown key
        ("experiment.compositions=[{preset: multi_3_7_23}]", "steps=abc"),
        ("env=pointmaze", "env.nosuch=1"),
        # group picks in another order than the cached composition's (sorted)
        ("experiment=single", "env=pointmass", "agent=dqn_maze", "seeds=2"),
    ],
)
def test_value_overrides_on_a_cached_composition_are_hydras_compose(overrides):
    assert shortcut(overrides) == hydras(overrides)


def cached(overrides: tuple, conf: str = CONF) -> dict:
    with initialize_config_dir(config_dir=conf, version_base="1.3"):
        return OmegaConf.to_container(compose("config", list(overrides)), resolve=True)


@pytest.mark.slow
@EVERY_CONFIG
@pytest.mark.parametrize(
    "overrides",
    [
        ("experiment=quick",),
        ("experiment=single", "agent=dqn_maze", "env=pointmass"),
        ("experiment=paper/paper_fig4",),
        ("experiment=maze/maze_umaze_realtime",),
        ("experiment=lifelong/lifelong_maze",),
        ("experiment=tuning/tuning_tiled_epsilon",),
        ("experiment=dims/dims3",),
        pytest.param(
            ("experiment=search/tune_shepherd",),
            marks=pytest.mark.skipif(not HAVE_OPTUNA, reason="the tune extra's sweeper"),
        ),
    ],
)
def test_a_composition_from_the_file_cache_is_hydras(overrides):
    cached(overrides)  # the second compose of these reads every file from the cache
    assert cached(overrides) == hydras(overrides)


def test_a_changed_config_file_is_read_again(tmp_path):
    path = tmp_path / "config.yaml"
    path.write_text("a: 1\n")
    assert cached((), str(tmp_path)) == {"a": 1}
    path.write_text("a: 2\n")  # the same size, and the same mtime: still read again
    os.utime(path, ns=(1, 1))
    assert cached((), str(tmp_path)) == {"a": 2}
    path.write_text("a: 3\n")
    os.utime(path, ns=(1, 1))
    assert cached((), str(tmp_path)) == {"a": 3}


def test_a_defaults_entry_that_interpolates_a_choice_composes_as_hydras(tmp_path):
    # the one kind of node for which the shortcut builds Hydra's map of known choices
    for group, option, value in (("db", "mysql", 1), ("db", "pg", 2), ("server", "mysql", 3)):
        (tmp_path / group).mkdir(exist_ok=True)
        (tmp_path / group / f"{option}.yaml").write_text(f"{group}_value: {value}\n")
    (tmp_path / "server" / "pg.yaml").write_text("server_value: 4\n")
    (tmp_path / "config.yaml").write_text("defaults:\n  - db: mysql\n  - server: ${db}\n")
    for overrides in ((), ("db=pg",)):
        with uncached(), initialize_config_dir(config_dir=str(tmp_path), version_base="1.3"):
            hydra = OmegaConf.to_container(compose("config", list(overrides)))
        assert cached(overrides, str(tmp_path)) == hydra
    assert hydra == {"db": {"db_value": 2}, "server": {"server_value": 4}}


def test_tmp_path_goes_to_ram_only_when_nobody_chose_a_place_and_it_has_room(tmp_path):
    from tests.temp_root import ram_root

    free = tmp_path / "free"
    free.mkdir()
    assert ram_root({}, shm=free, need=1) == free
    for name in ("PYTEST_DEBUG_TEMPROOT", "TMPDIR", "TEMP", "TMP"):
        assert ram_root({name: "/somewhere"}, shm=free, need=1) is None
    assert ram_root({"TMPDIR": ""}, shm=free, need=1) == free  # set but empty: no choice
    assert ram_root({}, shm=free, need=1 << 62) is None  # too small (a container's 64 MB)
    assert ram_root({}, shm=tmp_path / "missing", need=1) is None
    free.chmod(0o500)
    try:
        writable = os.access(free, os.W_OK)  # root writes anyway
        assert (ram_root({}, shm=free, need=1) == free) is writable
    finally:
        free.chmod(0o700)
