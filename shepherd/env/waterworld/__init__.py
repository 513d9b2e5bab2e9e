"""WaterWorld, exactly as PyGame Learning Environment plays it, single and batched.

- `rules`: the validated configuration and the constants PLE derives from it;
  `spawn`: the creep draws of a seed; `single` (`Board`, PLE's two axes line by line),
  `single_nd` (`BoardND`, any D) and `board` (`Boards`, E boards in lockstep) the engines.
- `envs`: the Gymnasium `WaterWorld` and `WaterWorldVectorEnv`; `spaces`: their
  observation layout and its `WorldView`; `render`: their frames.
- `ple_adapter`: the real PLE behind the same interface (needs `ple`);
  `policies`: reference controllers (random, greedy-velocity).
"""

from shepherd.env.waterworld.board import Boards, StepResult
from shepherd.env.waterworld.envs import WaterWorld, WaterWorldVectorEnv
from shepherd.env.waterworld.rules import Rules
from shepherd.env.waterworld.single import Board
from shepherd.env.waterworld.single_nd import first_deal_is_dead

__all__ = [
    "Board",
    "Boards",
    "Rules",
    "StepResult",
    "WaterWorld",
    "WaterWorldVectorEnv",
    "first_deal_is_dead",
]
