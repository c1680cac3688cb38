"""Checks the policy tests share."""

import json
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np


def assert_replays(make: Callable[[], Any], obs: Sequence[np.ndarray]) -> tuple[Any, list]:
    """A policy acts the same on the same observations: after ``reset()`` and as a second one.

    Returns:
        (the first policy, its actions on ``obs``).
    """
    a, b = make(), make()
    first = [a(o) for o in obs]
    a.reset()
    again = [a(o) for o in obs]
    other = [b(o) for o in obs]
    for x, y, z in zip(first, again, other, strict=True):
        np.testing.assert_array_equal(x, y)
        np.testing.assert_array_equal(x, z)
    return a, first


def assert_shipped(directory: Path) -> dict[str, Any]:
    """A shipped policy's directory: its four files, a few MB at most, a config without the
    training machine's paths.

    Returns:
        its ``config.json``.
    """
    for f in ("model.zip", "vecnormalize.json", "config.json", "README.md"):
        assert (directory / f).is_file(), f
    total = sum((directory / f).stat().st_size for f in ("model.zip", "vecnormalize.json"))
    assert total < 5 * 2**20  # a few MB at most
    cfg = json.loads((directory / "config.json").read_text())
    assert cfg["algo"] in ("sac", "ppo", "td3")
    assert not any(str(v).startswith("/") for v in cfg.values() if isinstance(v, str))
    return cfg
