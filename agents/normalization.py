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

    obs = venv.obs_rms
    return {
        "format": FORMAT,
        # a Dict observation: one running mean per normalised key
        "obs_rms": {k: rms(r) for k, r in obs.items()} if isinstance(obs, dict) else rms(obs),
        **({"norm_obs_keys": list(venv.norm_obs_keys)} if isinstance(obs, dict) else {}),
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
        obs = d["obs_rms"]
        per_key = {} if "mean" in obs else obs  # a Dict observation's: one per key
        for k, r in [*per_key.items(), *([] if per_key else [("obs_rms", obs)]),
                     ("ret_rms", d["ret_rms"])]:  # fmt: skip
            mean, var = np.asarray(r["mean"], dtype=np.float64), np.asarray(r["var"], np.float64)
            if mean.shape != var.shape or not (np.all(np.isfinite(mean)) and np.all(var >= 0)):
                raise ValueError(f"{k}: mean and var must be finite, of one shape, var >= 0")
            r["mean"], r["var"], r["count"] = mean, var, float(r["count"])
        if per_key and sorted(d.get("norm_obs_keys", [])) != sorted(per_key):
            raise ValueError("norm_obs_keys must name the keys of obs_rms")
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
        norm_obs_keys=d.get("norm_obs_keys"),
    )
    keyed = isinstance(vn.obs_rms, dict)
    if keyed != ("norm_obs_keys" in d):
        raise ValueError(f"{path}: statistics of {'a Dict' if not keyed else 'a Box'} observation")
    pairs = [(vn.obs_rms[k], d["obs_rms"][k], k) for k in vn.obs_rms] if keyed else [
        (vn.obs_rms, d["obs_rms"], "")]  # fmt: skip
    for r, saved, name in pairs:
        if saved["mean"].size != np.size(r.mean):
            raise ValueError(
                f"{path}: statistics of {saved['mean'].size} observation entries{name and ' '}"
                f"{name}, the env has {np.size(r.mean)}"
            )
    for r, saved, _ in [*pairs, (vn.ret_rms, d["ret_rms"], "")]:
        r.mean = saved["mean"].reshape(np.shape(r.mean))
        r.var = saved["var"].reshape(np.shape(r.var))
        r.count = saved["count"]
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
        #: a Dict observation's normalised keys (None: a Box observation)
        self.keys = d.get("norm_obs_keys")
        r = d["obs_rms"]
        self.mean = {k: r[k]["mean"] for k in self.keys} if self.keys else r["mean"]
        self.var = {k: r[k]["var"] for k in self.keys} if self.keys else r["var"]
        self.epsilon = d["epsilon"]
        self.clip_obs = d["clip_obs"]

    def normalize_obs(self, obs: Any) -> Any:
        """The normalised observation(s) (n, d) float32 (unchanged if it normalised none).

        A Dict observation (a dict of (n, ...) arrays): each normalised key with its own
        statistics, the others copied.
        """
        if self.keys is not None:
            out = {k: np.array(v, copy=True) for k, v in obs.items()}
            if self.norm_obs:
                for k in self.keys:
                    out[k] = self._z(obs[k], self.mean[k], self.var[k])
            return out
        if not self.norm_obs:
            return np.array(obs, copy=True)
        return self._z(obs, self.mean, self.var)

    def _z(self, obs: np.ndarray, mean: np.ndarray, var: np.ndarray) -> np.ndarray:
        z = (obs - mean) / np.sqrt(var + self.epsilon)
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
