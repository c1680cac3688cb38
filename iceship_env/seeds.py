"""Which episode seeds training may use and which the fixed evaluation protocol keeps.

``env.reset(seed=s)`` seeds the episode's conditions and uses ``s`` as the ice field's seed;
``env.reset()`` without a seed draws the field's seed as ``np_random.integers(2**31 - 1)``,
i.e. in ``[0, 2**31 - 1)``. Training therefore reaches seeds below ``TRAINING_SEED_BOUND``
only (its explicit seeds are checked against it: :func:`check_training_seed`), and every
seed at or above it is kept away from training: the benchmark's test episodes
(:func:`benchmark_seeds`) and the fixed validation episodes of learning curves
(:func:`validation_seeds`) live there, disjoint from each other.
"""

from __future__ import annotations

TRAINING_SEED_BOUND = 2**31 - 1  # env.reset() draws sim seeds in [0, this)
BENCHMARK_SEED_BASE = 2**31  # test episodes: BASE + 1000 * preset index + k
VALIDATION_SEED_BASE = 2**31 + 1_000_000  # validation episodes: BASE + 1000 * preset index + k
BENCHMARK_EPISODES = 20  # test episodes per preset
PRESET_ORDER = ("calm", "moderate", "severe")  # fixes each preset's seed block


def _block(base: int, preset: str, n: int) -> list[int]:
    if preset not in PRESET_ORDER:
        raise ValueError(f"preset must be one of {PRESET_ORDER}, got {preset!r}")
    if not isinstance(n, int) or isinstance(n, bool) or not 1 <= n <= 1000:
        raise ValueError(f"n must be an integer in [1, 1000], got {n!r}")
    start = base + 1000 * PRESET_ORDER.index(preset)
    return list(range(start, start + n))


def benchmark_seeds(preset: str, n: int = BENCHMARK_EPISODES) -> list[int]:
    """The reset seeds of the benchmark's first ``n`` test episodes of ``preset``."""
    return _block(BENCHMARK_SEED_BASE, preset, n)


def validation_seeds(preset: str, n: int = 5) -> list[int]:
    """The reset seeds of the fixed validation episodes during training (``n`` of them)."""
    return _block(VALIDATION_SEED_BASE, preset, n)


def check_training_seed(seed: int, n_envs: int = 1) -> int:
    """Check that training's env seeds ``seed .. seed + n_envs - 1`` stay below the bound.

    Raises:
        ValueError: naming ``seed`` and the valid range.
    """
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
    if seed + n_envs > TRAINING_SEED_BOUND:
        raise ValueError(
            f"seed must be in [0, {TRAINING_SEED_BOUND - n_envs}] with {n_envs} env(s): seeds "
            f">= {TRAINING_SEED_BOUND} are kept for evaluation, got {seed}"
        )
    return seed
