"""Checks the policy tests share."""

from collections.abc import Callable, Sequence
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
