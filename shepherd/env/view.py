"""What an agent may know of a world: the view of a batch of observations, and the step's events.

A game feeds agents through these two small records, not through its observation's
columns, so an agent plays any game that can fill them: WaterWorld's boards
(`shepherd.env.waterworld.spaces.waterworld_view`: the player and its C creeps, green ones good)
as well as a point-mass in a maze with one goal (G = 1, the goal good).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class WorldView:
    """E runs' controlled point and goals at one step; every array has a leading run axis.

    Attributes:
        point: (E, D) float64, the controlled point's position.
        velocity: (E, D) float64, its velocity.
        goals: (E, G, D) float64, where the G goals are (WaterWorld: the creeps' centres).
        good: (E, G) bool, whether each goal is good to reach (a green creep) or bad (a red
            one, to be avoided).

    The arrays may be views into the game's observation: `copy` makes a view that owns
    its arrays, for keeping it past the game's next step.
    """

    point: np.ndarray
    velocity: np.ndarray
    goals: np.ndarray
    good: np.ndarray

    @property
    def num_runs(self) -> int:
        return self.point.shape[0]

    @property
    def dims(self) -> int:
        return self.point.shape[1]

    @property
    def num_goals(self) -> int:
        return self.good.shape[1]

    def copy(self) -> WorldView:
        return WorldView(
            self.point.copy(), self.velocity.copy(), self.goals.copy(), self.good.copy()
        )


@dataclass(frozen=True)
class StepEvents:
    """What happened to E runs on one step.

    Attributes:
        good: (E,) ints, good goals reached (WaterWorld: green creeps caught).
        bad: (E,) ints, bad goals reached (red creeps caught).
        reset: (E,) bool, the world was reset within the step (a board re-dealt, a maze
            episode restarted), so the step's transition is not the action's consequence.
    """

    good: np.ndarray
    bad: np.ndarray
    reset: np.ndarray

    @classmethod
    def from_info(cls, info: dict) -> StepEvents:
        """From a vector env's step info with keys "green", "red" and "redealt", (E,) each:
        the keys `WaterWorldVectorEnv` and `PLEVectorEnv` give, and any game must give to
        be played by `shepherd.harness.runner.run_batch`."""
        return cls(info["green"], info["red"], info["redealt"])
