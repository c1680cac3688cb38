"""The optional extras of the package: whether their packages are installed, and what to do.

``train`` (stable-baselines3, torch, tensorboard, rich) trains SB3 agents and loads their
models; a missing package raises :class:`MissingExtraError` naming the extra to install.
"""

from __future__ import annotations

import importlib.util
from typing import Any


class MissingExtraError(ImportError, ValueError):
    """A package of an optional extra is not installed (a ValueError too: the CLI's exit 2)."""


def require_sb3() -> Any:
    """The ``stable_baselines3`` module, or a message naming the extra that installs it.

    Raises:
        MissingExtraError: stable-baselines3 (or torch) is missing: ``pip install -e .[train]``.
    """
    try:
        import stable_baselines3 as sb3
    except ImportError as e:
        raise MissingExtraError(
            f"training and SB3 models need the 'train' extra ({e.name or e}): "
            "pip install -e .[train]  (stable-baselines3, torch, tensorboard, rich)"
        ) from None
    return sb3


def has_module(name: str) -> bool:
    """Whether the module ``name`` can be imported (it is installed), without importing it."""
    return importlib.util.find_spec(name) is not None
