"""The simple baselines' kinds: random, greedy (greedy-velocity steering), scripted (a maze
controller that knows the map) and monolithic (one Q-learner on the game reward). Their
builders and checks, for the registry (`shepherd.harness.kinds.KINDS`)."""

from __future__ import annotations

from shepherd.harness.kinds.tabular import learner_args
from shepherd.harness.schema import ConfigError


def build_random(spec: dict, rules, e: int, rngs: list):
    from shepherd.agents.baselines import RandomAgent

    return RandomAgent(e, rngs, rules.num_actions)


def build_greedy(spec: dict, rules, e: int, rngs: list):
    from shepherd.agents.baselines import GreedyVelocityAgent

    return GreedyVelocityAgent(rules, e, spec["gain"])


def build_scripted(spec: dict, arena, e: int, rngs: list):
    from shepherd.agents.baselines import PathFollowAgent

    return PathFollowAgent(arena, e, spec["gain"])


def build_monolithic(spec: dict, rules, e: int, rngs: list):
    from shepherd.agents.baselines import MonolithicQ

    return MonolithicQ(
        rules, e, spec["resolutions"][0], spec["offset_resolution"], rng=rngs, **learner_args(spec)
    )


def waterworld_only(kind: str, plays: tuple, where: str, env_name: str, players: tuple) -> str:
    """The refusal of a kind whose model of the world is WaterWorld's (greedy's thrust
    impulse, monolithic's red and green offsets) on a goal task; `players`: the kinds that
    play `env_name` (each refusal takes the kind, the envs it plays, the composition, the
    env given and its players)."""
    return (
        f"agent.kind {kind} {where} plays WaterWorld only; on env.name={env_name} use one "
        f"of {', '.join(players)}"
    )


def maze_only(kind: str, plays: tuple, where: str, env_name: str, players: tuple) -> str:
    """The refusal of the maze controller off a goal task."""
    return (
        f"agent.kind {kind} {where} is a maze controller: it needs env.name one of "
        f"{', '.join(plays)}, got {env_name!r}"
    )


def check_scripted_tasks(spec: dict, env: dict, tasks: list, where: str) -> None:
    """Task events may move a map's goal or start cells, not its walls: the controller
    plans its paths on the walls it starts with."""
    if any(_moves_walls(env, e.change) for e in tasks):
        raise ConfigError(
            f"env.events: kind scripted {where} plans its paths on the walls it starts "
            "with; a map switched to other walls mid-run would strand it (moving the "
            "goal or start cells is fine)"
        )


def _moves_walls(env: dict, change) -> bool:
    """Whether a task event's change switches to a map whose walls differ from the run's."""
    from shepherd.env.goal.mazes import resolve_map
    from shepherd.lifelong.events import MazeMap

    if not isinstance(change, MazeMap):
        return False
    walls = lambda rows: [[cell == 1 for cell in row] for row in rows]  # noqa: E731
    return walls(resolve_map(env["maze"], env.get("maze_map"))[1]) != walls(change.rows)
