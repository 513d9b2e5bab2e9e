"""WaterWorld, exactly as PyGame Learning Environment plays it, single and batched."""

from shepherd.env.board import Boards, StepResult
from shepherd.env.rules import ACTION_NAMES, NUM_ACTIONS, Rules
from shepherd.env.single import Board
from shepherd.env.single_nd import first_deal_is_dead
from shepherd.env.waterworld import WaterWorld, WaterWorldVectorEnv

__all__ = [
    "ACTION_NAMES",
    "NUM_ACTIONS",
    "Board",
    "Boards",
    "Rules",
    "StepResult",
    "WaterWorld",
    "WaterWorldVectorEnv",
    "first_deal_is_dead",
]
