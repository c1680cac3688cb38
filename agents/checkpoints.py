"""The files of SB3 training runs: checkpoint names and where a model's statistics are.

SB3's ``CheckpointCallback`` names a checkpoint ``<prefix>_<steps>_steps.zip`` and its
companions ``<prefix>_<kind>_<steps>_steps.pkl`` (``kind``: ``vecnormalize``,
``replay_buffer``); a saved model's VecNormalize statistics lie beside it.
"""

from __future__ import annotations

from pathlib import Path


def vecnormalize_candidates(model: Path) -> list[Path]:
    """Where a model's VecNormalize statistics may be, in the order they are tried.

    ``<stem>_vecnormalize.pkl``; a checkpoint ``<prefix>_<n>_steps.zip``'s own
    ``<prefix>_vecnormalize_<n>_steps.pkl`` (SB3's ``CheckpointCallback``); ``vecnormalize.pkl``.
    """
    c = [model.with_name(model.stem + "_vecnormalize.pkl")]
    ck = checkpoint_parts(model)
    if ck is not None:
        c.append(checkpoint_file(model.parent, ck[0], "vecnormalize", ck[1]))
    c.append(model.with_name("vecnormalize.pkl"))
    return c


def checkpoint_parts(path: Path) -> tuple[str, int] | None:
    """(prefix, steps) of a ``CheckpointCallback`` file ``<prefix>_<steps>_steps.*``, or None."""
    parts = path.stem.split("_")
    if len(parts) >= 3 and parts[-1] == "steps" and parts[-2].isdigit():
        return "_".join(parts[:-2]), int(parts[-2])
    return None


def checkpoint_file(directory: Path, prefix: str, kind: str, steps: int) -> Path:
    """A checkpoint's companion file: ``<prefix>_<kind>_<steps>_steps.pkl`` (SB3's naming).

    Args:
        directory: the checkpoints' directory.
        prefix: the checkpoints' name prefix (the algo).
        kind: ``"vecnormalize"`` or ``"replay_buffer"``.
        steps: the checkpoint's env steps.
    """
    return directory / f"{prefix}_{kind}_{steps}_steps.pkl"
