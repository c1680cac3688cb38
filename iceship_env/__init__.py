"""Gymnasium environments of a ship in drifting pack ice (built on :mod:`sim`).

Importing the package registers ``PackIceShip-v0`` (idempotent), so both
``gym.make("PackIceShip-v0")`` (after ``import iceship_env``) and
``gym.make("iceship_env:PackIceShip-v0")`` work.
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
MAX_EPISODE_STEPS = 600  # 10 min of simulated time at the default 1 s control step


def register_envs() -> None:
    """Register ``PackIceShip-v0`` with Gymnasium (no-op when already registered)."""
    if ENV_ID not in registry:
        register(
            id=ENV_ID,
            entry_point="iceship_env.env:PackIceShipEnv",
            max_episode_steps=MAX_EPISODE_STEPS,
        )


register_envs()

__all__ = [
    "CONDITION_KEYS",
    "DEFAULT_REWARD_WEIGHTS",
    "ENV_ID",
    "MAX_EPISODE_STEPS",
    "OBS_FIELDS",
    "REWARD_TERMS",
    "StepRecord",
    "Conditions",
    "EnvConfig",
    "PackIceShipEnv",
    "observation_table",
    "register_envs",
]
