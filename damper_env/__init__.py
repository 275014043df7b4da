"""damper_env: turbine blades with an underplatform friction damper, as a Gymnasium env.

Importing the package registers ``damper_env/SemiActiveDamper-v0`` (one decision per 1 ms)
and ``damper_env/SemiActiveDamperCycle-v0`` (one decision per excitation cycle).
"""

from gymnasium.envs.registration import register, registry

ENV_ID = "damper_env/SemiActiveDamper-v0"
MAX_EPISODE_STEPS = 2000
CYCLE_ENV_ID = "damper_env/SemiActiveDamperCycle-v0"
#: decisions (excitation cycles) per episode of the per-cycle env, about 2 s
CYCLE_MAX_EPISODE_STEPS = 48
#: every env this package registers
ENV_IDS = (ENV_ID, CYCLE_ENV_ID)

if ENV_ID not in registry:
    register(
        id=ENV_ID,
        entry_point="damper_env.envs.semi_active:SemiActiveDamperEnv",
        vector_entry_point="damper_env.envs.vector:DamperVectorEnv",
        max_episode_steps=MAX_EPISODE_STEPS,
    )

if CYCLE_ENV_ID not in registry:
    register(
        id=CYCLE_ENV_ID,
        entry_point="damper_env.envs.per_cycle:SemiActiveDamperCycleEnv",
        vector_entry_point="damper_env.envs.cycle_vector:DamperCycleVectorEnv",
        max_episode_steps=CYCLE_MAX_EPISODE_STEPS,
    )

__version__ = "0.1.0"
__all__ = ["ENV_ID", "MAX_EPISODE_STEPS", "CYCLE_ENV_ID", "CYCLE_MAX_EPISODE_STEPS", "ENV_IDS"]
