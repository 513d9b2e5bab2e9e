"""shepherd: modular real-time RL from many tiny tabular learners (Id Shepherds)."""

import gymnasium

__version__ = "0.1.0"

ENV_ID = "shepherd/WaterWorld-v0"

if ENV_ID not in gymnasium.registry:
    gymnasium.register(
        id=ENV_ID,
        entry_point="shepherd.env.waterworld.envs:WaterWorld",
        vector_entry_point="shepherd.env.waterworld.envs:WaterWorldVectorEnv",
    )
