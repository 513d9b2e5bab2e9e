"""The agent kinds' registry: a kind is one entry, its keys one family's schema, and the
harness (compose, checks, factory) asks the registry, not the kind's name."""

import dataclasses

import pytest
from helpers import composed

from shepherd.agents.baselines import GreedyVelocityAgent
from shepherd.agents.deep import DEEP_KINDS, DEEP_SPEC_KEYS, HER_KINDS
from shepherd.harness import events
from shepherd.harness.checks import check
from shepherd.harness.compose import compositions
from shepherd.harness.factory import make_agent, world_of
from shepherd.harness.kinds import EVENTFUL_KINDS, KINDS, Kind
from shepherd.harness.kinds.baselines import build_greedy, waterworld_only
from shepherd.harness.schema import (
    AGENT_FAMILIES,
    WATERWORLD_ENVS,
    AgentConfig,
    BaselineAgentConfig,
    ConfigError,
    union_schema,
)


def test_each_kind_keeps_keys_of_its_familys_schema_only():
    for name, kind in KINDS.items():
        assert kind.schema in AGENT_FAMILIES, name
        assert (
            {"kind", "name"} <= set(kind.keys) <= {f.name for f in dataclasses.fields(kind.schema)}
        )


def test_agent_config_is_the_union_of_the_families():
    union = {f.name for f in dataclasses.fields(AgentConfig)}
    assert union == {f.name for family in AGENT_FAMILIES for f in dataclasses.fields(family)}
    assert AgentConfig().kind == "shepherd"


def test_families_that_disagree_on_a_shared_key_are_refused():
    @dataclasses.dataclass
    class Other:
        kind: str = "other"
        gamma: float = 0.5  # the Shepherds' is 0.9: a spec's value would depend on its family

    with pytest.raises(TypeError, match="Other.gamma"):
        union_schema("Both", (AGENT_FAMILIES[0], Other), "")


def test_the_registry_agrees_with_the_layers_below():
    """The event parser's and the deep agents' own kind lists are the registry's."""
    assert EVENTFUL_KINDS == events.EVENTFUL_KINDS
    assert DEEP_KINDS == tuple(k for k, kind in KINDS.items() if kind.build is None)
    assert set(HER_KINDS) <= set(DEEP_KINDS)
    assert KINDS["dqn"].keys == DEEP_SPEC_KEYS


def test_a_kind_is_one_registry_entry(monkeypatch):
    """A new kind, added as one entry only, composes, is checked and builds."""
    kind = Kind(
        BaselineAgentConfig,
        "greedy",  # starts from the greedy preset's gain
        keys=("kind", "name", "gain"),
        build=build_greedy,
        envs=WATERWORLD_ENVS,
        refuse_env=waterworld_only,
    )
    monkeypatch.setitem(KINDS, "steer", kind)
    cfg = composed("experiment=single", "experiment.compositions=[{kind: steer, gain: 3}]")
    (spec,) = compositions(check(cfg))
    assert spec == {"kind": "steer", "name": "steer", "gain": 3}
    agent = make_agent(spec, world_of(cfg["env"]), [0, 1])
    assert isinstance(agent, GreedyVelocityAgent) and agent.num_runs == 2
    goal = composed("experiment=single", "env=pointmass", "experiment.compositions=[{kind: steer}]")
    with pytest.raises(ConfigError, match="agent.kind steer .composition steer. plays WaterWorld"):
        check(goal)


def test_deep_settings_carry_every_deep_key_of_the_spec():
    # what the deep agents read, instead of the spec: each key of the spec, and her and
    # observation at their UNSET values where a spec leaves them out (unchecked: the
    # checks need the deep extra, the settings do not)
    from shepherd.harness.kinds.deep import deep_settings

    (sac,) = compositions(composed("agent=sac_her", "env=pointmass", "experiment=single"))
    settings = deep_settings(sac)
    assert (settings.kind, settings.gamma, settings.epsilon) == ("sac", sac["gamma"], None)
    assert settings.her is True and settings.net_arch == tuple(sac["net_arch"])
    assert settings.sb3_kwargs == sac["sb3_kwargs"] and settings.observation == "raw"
    (dqn,) = compositions(composed("agent=dqn", "experiment=single", "agent.net_arch=null"))
    assert "her" not in dqn and "observation" not in dqn  # UNSET: left out of the spec
    settings = deep_settings(dqn)
    assert (settings.epsilon, settings.learning_rate) == (dqn["epsilon"], dqn["learning_rate"])
    assert settings.her is False and settings.observation == "raw" and settings.net_arch is None
