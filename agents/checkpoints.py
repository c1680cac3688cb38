"""The files of SB3 training runs: checkpoint names, where a model's statistics are, saving.

SB3's ``CheckpointCallback`` names a checkpoint ``<prefix>_<steps>_steps.zip`` and its
companions ``<prefix>_<kind>_<steps>_steps.<ext>`` (``kind``: ``vecnormalize``, saved here
as JSON, :mod:`agents.normalization`; ``replay_buffer``, SB3's pickle); a saved model's
VecNormalize statistics lie beside it. Every file is written to a temporary name and
renamed (:func:`sim.study.outputs.atomic_path`), so a full disk or a stop never leaves a
truncated model or checkpoint.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

#: The extension of each kind of checkpoint companion.
COMPANION_EXT = {"vecnormalize": "json", "replay_buffer": "pkl"}


def vecnormalize_candidates(model: Path, ext: str = "json") -> list[Path]:
    """Where a model's VecNormalize statistics may be, in the order they are tried.

    ``<stem>_vecnormalize.<ext>``; a checkpoint ``<prefix>_<n>_steps.zip``'s own
    ``<prefix>_vecnormalize_<n>_steps.<ext>`` (SB3's ``CheckpointCallback``);
    ``vecnormalize.<ext>``. ``ext``: ``"json"`` (the project's), ``"pkl"`` (SB3's pickle,
    looked for only to say that it is not loaded).
    """
    c = [model.with_name(f"{model.stem}_vecnormalize.{ext}")]
    ck = checkpoint_parts(model)
    if ck is not None:
        c.append(checkpoint_file(model.parent, ck[0], "vecnormalize", ck[1], ext))
    c.append(model.with_name(f"vecnormalize.{ext}"))
    return c


def checkpoint_parts(path: Path) -> tuple[str, int] | None:
    """(prefix, steps) of a ``CheckpointCallback`` file ``<prefix>_<steps>_steps.*``, or None."""
    parts = path.stem.split("_")
    if len(parts) >= 3 and parts[-1] == "steps" and parts[-2].isdigit():
        return "_".join(parts[:-2]), int(parts[-2])
    return None


def checkpoint_file(
    directory: Path, prefix: str, kind: str, steps: int, ext: str | None = None
) -> Path:
    """A checkpoint's companion file: ``<prefix>_<kind>_<steps>_steps.<ext>`` (SB3's naming).

    Args:
        directory: the checkpoints' directory.
        prefix: the checkpoints' name prefix (the algo).
        kind: ``"vecnormalize"`` or ``"replay_buffer"``.
        steps: the checkpoint's env steps.
        ext: the extension (default: the kind's, :data:`COMPANION_EXT`).
    """
    return directory / f"{prefix}_{kind}_{steps}_steps.{ext or COMPANION_EXT[kind]}"


def save_model(model: Any, path: str | Path) -> Path:
    """``model.save`` to ``path`` atomically (a temporary file, then renamed)."""
    from sim.study.outputs import atomic_path

    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        model.save(f)
    return Path(path)


def save_replay_buffer(model: Any, path: str | Path) -> Path:
    """``model.save_replay_buffer`` to ``path`` atomically."""
    from sim.study.outputs import atomic_path

    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        model.save_replay_buffer(f)
    return Path(path)


def checkpoint_callback(save_freq: int, directory: Path, prefix: str, replay_buffer: bool) -> Any:
    """SB3's ``CheckpointCallback`` whose files are written atomically, the statistics as JSON.

    Args:
        save_freq: calls (env steps / n_envs) between checkpoints.
        directory: where the checkpoints go.
        prefix: their name prefix (the algo).
        replay_buffer: save the replay buffer too (off-policy algos).
    """
    from stable_baselines3.common.callbacks import CheckpointCallback

    from .normalization import save_stats

    class AtomicCheckpoint(CheckpointCallback):
        def _on_step(self) -> bool:
            if self.n_calls % self.save_freq != 0:
                return True
            n = int(self.num_timesteps)
            save_model(self.model, directory / f"{prefix}_{n}_steps.zip")
            if replay_buffer and getattr(self.model, "replay_buffer", None) is not None:
                save_replay_buffer(
                    self.model, checkpoint_file(directory, prefix, "replay_buffer", n)
                )
            vn = self.model.get_vec_normalize_env()
            if vn is not None:
                save_stats(vn, checkpoint_file(directory, prefix, "vecnormalize", n))
            return True

    return AtomicCheckpoint(save_freq=save_freq, save_path=str(directory), name_prefix=prefix)
