"""The agent kinds: which config keys each kind's spec holds (so enter its run hashes and
_run.json), and the agent preset (conf/agent/<preset>.yaml) a composition of that kind
starts from when the experiment's `agent` is of another kind."""

from __future__ import annotations

from dataclasses import dataclass, fields

from shepherd.agents.deep import DEEP_KEYS, DEEP_SPEC_KEYS, SAC_SPEC_KEYS
from shepherd.harness.schema import AgentConfig


@dataclass(frozen=True)
class Kind:
    keys: tuple[str, ...]  # the spec's keys, `kind` and `name` among them
    preset: str  # a preset of conf/agent/, loaded as presets.<preset> by conf/config.yaml


#: The Shepherds' keys: every key but the deep kinds'. A Shepherd reads fewer (not
#: priorities, mode, tolerance, gain or offset_resolution) but its spec has always held
#: them: dropping them would give every stored Shepherd run another hash.
SHEPHERD_KEYS = tuple(f.name for f in fields(AgentConfig) if f.name not in DEEP_KEYS)

KINDS = {
    "shepherd": Kind(SHEPHERD_KEYS, "shepherd"),
    "multi": Kind(SHEPHERD_KEYS, "multi_3_7_23"),
    "random": Kind(("kind", "name", "hold"), "random"),
    "greedy": Kind(("kind", "name", "gain"), "greedy"),
    "scripted": Kind(("kind", "name", "gain"), "scripted"),
    "monolithic": Kind(
        ("kind", "name", "resolutions", "offset_resolution", "alpha", "gamma", "epsilon", "q_init"),
        "monolithic",
    ),
    "dqn": Kind(DEEP_SPEC_KEYS, "dqn"),
    "ppo": Kind(DEEP_SPEC_KEYS, "ppo"),
    "sac": Kind(SAC_SPEC_KEYS, "sac_her"),  # goal tasks only (shepherd/agents/deep_goal.py)
}
AGENT_KINDS = tuple(KINDS)

#: Keys that leave no trace in a spec at their old behaviour, so the runs made before
#: the key existed keep their hashes.
UNSET = {
    "velocity_edges": None,
    "red_weights": None,
    "red_scale": "fixed",
    "hold": 1,
    "replay": 0,
    "hold_until": "steps",
    "hold_unit": None,
    "brake": False,
    "her": False,
    "observation": "raw",
    "weights": "given",
    "weight_rate": 0.5,
    "events": [],
    "n_step": 1,
    "n_step_max": False,
    "tilings": 1,
    "tiling_offsets": "diagonal",
}


def spec_of(values: dict) -> dict:
    """A full agent config (`values["kind"]` one of KINDS) as its kind's spec: the kind's
    keys only, those of UNSET at their old value left out."""
    keys = KINDS[values["kind"]].keys
    # of the old value's type too: `tilings: true` is no 1 to leave out, but a value to refuse
    return {
        k: v
        for k, v in values.items()
        if k in keys and not (k in UNSET and v == UNSET[k] and type(v) is type(UNSET[k]))
    }
