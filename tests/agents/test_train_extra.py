"""Training without the 'train' extra says which extra to install."""

import builtins

import pytest

from agents.extras import MissingExtraError, require_sb3


def test_missing_sb3_names_the_extra(monkeypatch):
    real_import = builtins.__import__

    def no_sb3(name, *a, **k):
        if name == "stable_baselines3" or name.startswith("stable_baselines3."):
            raise ModuleNotFoundError("No module named 'stable_baselines3'", name=name)
        return real_import(name, *a, **k)

    monkeypatch.setattr(builtins, "__import__", no_sb3)
    with pytest.raises(MissingExtraError, match=r"pip install -e \.\[train\]") as ei:
        require_sb3()
    assert isinstance(ei.value, ValueError)  # the command line's exit 2 with the message
