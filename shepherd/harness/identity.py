"""What makes two runs the same computation: the game's identity, a composition's spec, the
budget and the seed, hashed. Nothing about where, when or how (workers, kernels) enters."""

from __future__ import annotations

import hashlib
import json

from shepherd.harness.schema import GOAL_ENV_NAMES


def fingerprint(data: dict) -> str:
    """A short stable hash of a JSON-able dict."""
    text = json.dumps(data, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def game_identity(env: dict) -> dict:
    """The env config keys that change the game: for WaterWorld `dims` only when not PLE's
    2, `depth` only when there is a z axis, so D = 2 runs keep the hashes they had before
    `dims`; a goal task's keys all (they came together), but `brake` only when true;
    `events` only when there are
    some, so runs without task events keep the hashes they had before events, and in step
    order (they are played so), so that one schedule written in two orders is one game."""
    env = {k: v for k, v in env.items() if not (k == "events" and not v)}
    if env.get("events"):
        env["events"] = _by_step(env["events"])
    if env.get("name") in GOAL_ENV_NAMES:  # `brake` only when on: it came after them
        return {k: v for k, v in env.items() if not (k == "brake" and v is False)}
    dims = env.get("dims", 2)
    return {
        k: v
        for k, v in env.items()
        if not (k == "dims" and dims == 2) and not (k == "depth" and dims != 3)
    }


def _by_step(events: list) -> list:
    """Events sorted by step, stably: events of one step keep their written order (it is
    the order they are applied in), so events already in order are left as they are."""
    steps = [e.get("step") if isinstance(e, dict) else None for e in events]
    if not all(isinstance(s, int) for s in steps):  # malformed: the checks name it
        return list(events)
    return [e for _, e in sorted(zip(steps, events), key=lambda pair: pair[0])]


def config_identity(config: dict) -> dict:
    """A run's config (_run.json's `config`: env, agent, steps) as what it computes, seed
    aside: configs written by versions that added keys at their old behaviour compare equal."""
    return {
        "env": game_identity(config.get("env") or {}),
        "agent": config.get("agent"),
        "steps": config.get("steps"),
    }


def run_hash(env: dict, spec: dict, steps: int, seed: int) -> str:
    """The identity of one run: what it computes, nothing about where or how.

    A run whose first deal is dead (no green) is marked: its bytes changed when continuous
    play began re-dealing that deal on the first step, as PLE does; the adapter always
    did, so env=ple runs keep their hash, as do all runs of other seeds."""
    from shepherd.env import first_deal_is_dead
    from shepherd.harness.envs import rules_of

    identity = {"env": game_identity(env), "agent": spec, "steps": steps, "seed": seed}
    if env.get("name") in GOAL_ENV_NAMES:
        return fingerprint(identity)
    rules = rules_of(env)
    if env.get("name") != "ple" and first_deal_is_dead(rules, seed):
        identity["redeal_first"] = True
    return fingerprint(identity)
