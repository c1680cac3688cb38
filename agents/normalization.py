"""VecNormalize statistics in a file that runs no code when read (JSON).

SB3 saves ``VecNormalize`` with ``pickle``, and reading a pickle can run any code it names.
The project saves the statistics as JSON instead (``vecnormalize.json``: the observation's
and the return's running mean, variance and count, ``clip_obs``, ``clip_reward``,
``epsilon``, ``gamma``, ``norm_obs``, ``norm_reward``); the floats are written as Python's
shortest repr, so they read back bitwise. A legacy ``vecnormalize.pkl`` is refused; a file
one trusts converts with ``python -m agents.normalization PKL`` (which does unpickle it).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

#: The format's name and version, recorded in the file.
FORMAT = "iceship-vecnormalize-1"
#: The statistics file of a saved model (beside ``model.zip``).
STATS_FILE = "vecnormalize.json"
#: SB3's pickle of the statistics (refused).
LEGACY_FILE = "vecnormalize.pkl"


def stats_of(venv: Any) -> dict[str, Any]:
    """The statistics of a ``VecNormalize`` (its running means and settings) as a dict."""

    def rms(r: Any) -> dict[str, Any]:
        return {
            "mean": np.asarray(r.mean, dtype=np.float64).tolist(),
            "var": np.asarray(r.var, dtype=np.float64).tolist(),
            "count": float(r.count),
        }

    return {
        "format": FORMAT,
        "obs_rms": rms(venv.obs_rms),
        "ret_rms": rms(venv.ret_rms),
        "clip_obs": float(venv.clip_obs),
        "clip_reward": float(venv.clip_reward),
        "epsilon": float(venv.epsilon),
        "gamma": float(venv.gamma),
        "norm_obs": bool(venv.norm_obs),
        "norm_reward": bool(venv.norm_reward),
    }


def save_stats(venv: Any, path: str | Path) -> Path:
    """Write a ``VecNormalize``'s statistics to ``path`` (JSON, atomically)."""
    from sim.study.outputs import write_atomic

    write_atomic(path, json.dumps(stats_of(venv), indent=1) + "\n")
    return Path(path)


def read_stats(path: str | Path) -> dict[str, Any]:
    """The statistics in ``path``, checked.

    Raises:
        ValueError: naming the file: a pickle (refused: reading it can run code), not JSON,
            or not statistics of this format.
    """
    p = Path(path)
    if p.suffix == ".pkl":
        raise ValueError(
            f"{p} is a pickle, and loading a pickle can run any code in it: it is not loaded. "
            f"If you trust the file, convert it once with `python -m agents.normalization {p}` "
            f"(that unpickles it) to {p.with_suffix('.json').name}"
        )
    try:
        d = json.loads(p.read_text())
    except json.JSONDecodeError as e:
        raise ValueError(f"{p} is not JSON: {e}") from None
    if not isinstance(d, dict) or d.get("format") != FORMAT:
        raise ValueError(f"{p}: not VecNormalize statistics of format {FORMAT!r}")
    try:
        for k in ("obs_rms", "ret_rms"):
            r = d[k]
            mean, var = np.asarray(r["mean"], dtype=np.float64), np.asarray(r["var"], np.float64)
            if mean.shape != var.shape or not (np.all(np.isfinite(mean)) and np.all(var >= 0)):
                raise ValueError(f"{k}: mean and var must be finite, of one shape, var >= 0")
            r["mean"], r["var"], r["count"] = mean, var, float(r["count"])
        for k in ("clip_obs", "clip_reward", "epsilon", "gamma"):
            d[k] = float(d[k])
    except (KeyError, TypeError, ValueError) as e:
        raise ValueError(f"{p}: bad statistics ({e})") from None
    return d


def load_vecnormalize(path: str | Path, venv: Any) -> Any:
    """A ``VecNormalize`` around ``venv`` holding the statistics of ``path`` (training on)."""
    from stable_baselines3.common.vec_env import VecNormalize

    d = read_stats(path)
    vn = VecNormalize(
        venv,
        norm_obs=bool(d["norm_obs"]),
        norm_reward=bool(d["norm_reward"]),
        clip_obs=d["clip_obs"],
        clip_reward=d["clip_reward"],
        gamma=d["gamma"],
        epsilon=d["epsilon"],
    )
    n = int(np.prod(vn.observation_space.shape))
    if d["obs_rms"]["mean"].size != n:
        raise ValueError(
            f"{path}: statistics of {d['obs_rms']['mean'].size} observation entries, "
            f"the env has {n}"
        )
    for k in ("obs_rms", "ret_rms"):
        r = getattr(vn, k)
        r.mean = d[k]["mean"].reshape(np.shape(r.mean))
        r.var = d[k]["var"].reshape(np.shape(r.var))
        r.count = d[k]["count"]
    return vn


class ObsNormalizer:
    """The observation normalisation of saved statistics, without an env (evaluation).

    ``normalize_obs`` is VecNormalize's own: ``clip((obs - mean) / sqrt(var + epsilon),
    -clip_obs, clip_obs)`` as float32, the same operations, so the same bits.

    Args:
        path: the statistics file (:func:`read_stats`).
    """

    def __init__(self, path: str | Path) -> None:
        d = read_stats(path)
        self.path = Path(path)
        self.norm_obs = bool(d["norm_obs"])
        self.mean = d["obs_rms"]["mean"]
        self.var = d["obs_rms"]["var"]
        self.epsilon = d["epsilon"]
        self.clip_obs = d["clip_obs"]
        self.size = int(self.mean.size)

    def normalize_obs(self, obs: np.ndarray) -> np.ndarray:
        """The normalised observation(s) (n, d) float32 (unchanged if it normalised none)."""
        if not self.norm_obs:
            return np.array(obs, copy=True)
        z = (obs - self.mean) / np.sqrt(self.var + self.epsilon)
        return np.clip(z, -self.clip_obs, self.clip_obs).astype(np.float32)


def convert_pickle(pkl: str | Path, out: str | Path | None = None) -> Path:
    """Convert SB3's ``vecnormalize.pkl`` to the JSON statistics beside it (or at ``out``).

    This unpickles ``pkl``, which runs any code it holds: only for a file one trusts.
    """
    import pickle

    src = Path(pkl)
    with open(src, "rb") as f:
        venv = pickle.load(f)  # noqa: S301 - the explicit, documented conversion
    return save_stats(venv, Path(out) if out is not None else src.with_suffix(".json"))


def main(argv: list[str] | None = None) -> int:
    """``python -m agents.normalization PKL [OUT]``: convert a trusted pickle to JSON."""
    args = sys.argv[1:] if argv is None else argv
    if len(args) not in (1, 2):
        print("usage: python -m agents.normalization VECNORMALIZE.pkl [OUT.json]", file=sys.stderr)
        return 2
    print(f"unpickling {args[0]} (this runs any code in it) ...")
    print(f"wrote {convert_pickle(*args)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
