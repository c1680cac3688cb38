"""An env's observation and action spaces as the learners see them: a ``Box`` or a ``Dict``.

``PackIceShip-v0`` observes a ``Box`` vector; ``PackIceTransit-v0`` a ``Dict`` (``state``
and the ``ice_map`` image). SB3 trains a ``Dict`` with ``MultiInputPolicy`` (its
``CombinedExtractor``: every entry flattened and concatenated), ``VecNormalize``
normalising each key; RLlib flattens it with its ``FlattenObservations`` connector
(:func:`rllib_flatten`, the same function at evaluation).
"""

from __future__ import annotations

from typing import Any

import numpy as np


def is_dict(space: Any) -> bool:
    """Whether ``space`` is a ``gymnasium.spaces.Dict``."""
    from gymnasium import spaces

    return isinstance(space, spaces.Dict)


def sb3_policy(space: Any) -> str:
    """SB3's policy for an observation space: ``MultiInputPolicy`` (a Dict) or ``MlpPolicy``."""
    return "MultiInputPolicy" if is_dict(space) else "MlpPolicy"


def obs_keys(space: Any) -> list[str] | None:
    """The keys of a Dict observation space (in the space's order), None for a Box."""
    return list(space.spaces) if is_dict(space) else None


def batch(obs: Any) -> Any:
    """One observation as a batch of one: (1, ...) float32 (each entry of a Dict)."""
    if isinstance(obs, dict):
        return {k: np.asarray(v, dtype=np.float32)[None] for k, v in obs.items()}
    return np.asarray(obs, dtype=np.float32)[None]


def same_space(a: Any, b: Any) -> bool:
    """Whether two observation spaces have the same structure and shapes (not bounds)."""
    if is_dict(a) or is_dict(b):
        return (is_dict(a) and is_dict(b) and list(a.spaces) == list(b.spaces)
                and all(same_space(a[k], b[k]) for k in a.spaces))  # fmt: skip
    return tuple(a.shape) == tuple(b.shape)


def describe(space: Any) -> str:
    """A short text of an observation space's shapes (``Dict(state=(14,), ice_map=(2, 8, 8))``)."""
    if is_dict(space):
        return "Dict(" + ", ".join(f"{k}={tuple(s.shape)}" for k, s in space.spaces.items()) + ")"
    return str(tuple(space.shape))


def rllib_flatten(space: Any, obs: Any) -> np.ndarray:
    """A Dict observation flattened as RLlib's ``FlattenObservations`` connector does (1-D)."""
    from ray.rllib.utils.numpy import flatten_inputs_to_1d_tensor
    from ray.rllib.utils.spaces.space_utils import get_base_struct_from_space

    flat = flatten_inputs_to_1d_tensor(
        inputs=obs, spaces_struct=get_base_struct_from_space(space), batch_axis=False
    )
    return np.asarray(flat, dtype=np.float32)
