"""Gymnasium environments of a ship in drifting pack ice (built on :mod:`sim`).

Importing the package registers ``PackIceShip-v0`` (station keeping, moored) and
``PackIceTransit-v0`` (a transit under own power, :mod:`iceship_env.transit`) and
``PackIceNavigation-v0`` (to a goal line through leads and bands,
:mod:`iceship_env.navigation`), idempotent,
so both ``gym.make("PackIceShip-v0")`` (after ``import iceship_env``) and
``gym.make("iceship_env:PackIceShip-v0")`` work (and the same for the transit).
"""

import os

# one numba thread per process (vector-env workers): before numba is first imported
os.environ.setdefault("NUMBA_NUM_THREADS", "1")

from gymnasium.envs.registration import register, registry  # noqa: E402

from .conditions import CONDITION_KEYS, Conditions  # noqa: E402
from .config import EnvConfig  # noqa: E402
from .env import PackIceShipEnv  # noqa: E402
from .observation import OBS_FIELDS, observation_table  # noqa: E402
from .record import StepRecord  # noqa: E402
from .reward import DEFAULT_REWARD_WEIGHTS, REWARD_TERMS  # noqa: E402

ENV_ID = "PackIceShip-v0"
TRANSIT_ENV_ID = "PackIceTransit-v0"
NAVIGATION_ENV_ID = "PackIceNavigation-v0"
MAX_EPISODE_STEPS = 600  # 10 min of simulated time at the default 1 s control step
#: 25 min: the 1 km passage at 1 m/s, under way from rest, with room for a detour
NAVIGATION_MAX_EPISODE_STEPS = 1500
_ENTRY_POINTS = {
    ENV_ID: "iceship_env.env:PackIceShipEnv",
    TRANSIT_ENV_ID: "iceship_env.transit:PackIceTransitEnv",
    NAVIGATION_ENV_ID: "iceship_env.navigation:PackIceNavigationEnv",
}


def register_envs() -> None:
    """Register the three envs (no-op when registered)."""
    for env_id, entry in _ENTRY_POINTS.items():
        if env_id not in registry:
            steps = (
                NAVIGATION_MAX_EPISODE_STEPS if env_id == NAVIGATION_ENV_ID else MAX_EPISODE_STEPS
            )
            register(id=env_id, entry_point=entry, max_episode_steps=steps)


register_envs()

__all__ = [
    "CONDITION_KEYS",
    "DEFAULT_REWARD_WEIGHTS",
    "ENV_ID",
    "MAX_EPISODE_STEPS",
    "NAVIGATION_ENV_ID",
    "NAVIGATION_MAX_EPISODE_STEPS",
    "TRANSIT_ENV_ID",
    "OBS_FIELDS",
    "REWARD_TERMS",
    "StepRecord",
    "Conditions",
    "EnvConfig",
    "PackIceShipEnv",
    "observation_table",
    "register_envs",
]
