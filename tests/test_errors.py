"""Every error class of the project crosses a process boundary: it pickles with its message."""

from __future__ import annotations

import ast
import importlib
import pickle
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("sim", "iceship_env", "agents")

# an instance of each project error class, as the code raises it
SAMPLES = {
    "sim.errors.SimulationError": lambda cls: cls("kinetic energy blow-up", 1.25, 7, "energy"),
    "agents.extras.MissingExtraError": lambda cls: cls("training needs the 'train' extra"),
    "sim.study.backends.CaseError": lambda cls: cls(_failure()),
}


def _failure():
    from sim.study.backends import CaseFailure

    message = "kinetic energy blow-up at t = 0.1000 s (floe 0)"
    return CaseFailure(1, "SweepCase(value=100.0)", "SimulationError", message, "Traceback")


def _error_classes() -> list[str]:
    """module.Class of every class named ``*Error`` or ``*Exception`` in the packages."""
    found = []
    for pkg in PACKAGES:
        for path in sorted((ROOT / pkg).rglob("*.py")):
            tree = ast.parse(path.read_text())
            mod = ".".join(path.relative_to(ROOT).with_suffix("").parts)
            for node in ast.walk(tree):
                if isinstance(node, ast.ClassDef) and node.name.endswith(("Error", "Exception")):
                    found.append(f"{mod}.{node.name}")
    return found


def test_every_error_class_has_a_sample():
    assert sorted(_error_classes()) == sorted(SAMPLES)


@pytest.mark.parametrize("name", sorted(SAMPLES))
def test_errors_pickle_with_their_message_and_attributes(name):
    mod, cls_name = name.rsplit(".", 1)
    cls = getattr(importlib.import_module(mod), cls_name)
    e = SAMPLES[name](cls)
    back = pickle.loads(pickle.dumps(e))
    assert type(back) is cls
    assert str(back) == str(e) and back.args == e.args
    assert vars(back) == vars(e)


def test_simulation_error_keeps_its_fields():
    from sim.errors import SimulationError

    e = SimulationError("non-finite floe state", 2.5, 3, "nonfinite")
    back = pickle.loads(pickle.dumps(e))
    assert str(back) == "non-finite floe state at t = 2.5000 s (floe 3)"
    assert (back.message, back.time, back.floe, back.reason) == (
        "non-finite floe state", 2.5, 3, "nonfinite",
    )  # fmt: skip


def test_cases_failed_pickles_with_its_failures():
    from sim.study.backends import CasesFailed

    e = CasesFailed([_failure()], 2)
    back = pickle.loads(pickle.dumps(e))
    assert type(back) is CasesFailed and str(back) == str(e)
    assert back.failures == e.failures and back.total == 2
