"""The tests' own shortcut: helpers.composed applies value overrides to a cached
composition of the group choices, which must be exactly Hydra's compose of them all."""

import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from tests.helpers import CONF, _composed


def hydras(overrides: tuple):
    """Hydra's own composition of `overrides`, or the error it raises (type and text)."""
    try:
        with initialize_config_dir(config_dir=CONF, version_base="1.3"):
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
    ],
)
def test_value_overrides_on_a_cached_composition_are_hydras_compose(overrides):
    assert shortcut(overrides) == hydras(overrides)
