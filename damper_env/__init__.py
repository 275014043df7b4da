"""damper_env: turbine blades with an underplatform friction damper, as a Gymnasium env.

Importing the package registers ``damper_env/SemiActiveDamper-v0``.
"""

from gymnasium.envs.registration import register, registry

ENV_ID = "damper_env/SemiActiveDamper-v0"
MAX_EPISODE_STEPS = 2000

if ENV_ID not in registry:
    register(
        id=ENV_ID,
        entry_point="damper_env.envs.semi_active:SemiActiveDamperEnv",
        vector_entry_point="damper_env.envs.vector:DamperVectorEnv",
        max_episode_steps=MAX_EPISODE_STEPS,
    )

__version__ = "0.1.0"
__all__ = ["ENV_ID", "MAX_EPISODE_STEPS"]
