"""Parameter checks (sim.checks): one message format, bools never numbers, numpy by choice."""

import math

import numpy as np
import pytest

import sim
from sim.checks import integer, is_real, nonneg, positive, real_in


def test_is_real():
    for v in (1, 1.5, np.float64(2.0)):  # np.float64 is a float
        assert is_real(v) and is_real(v, numpy_scalars=True)
    for v in (np.float32(1.0), np.int64(3)):
        assert not is_real(v) and is_real(v, numpy_scalars=True)
    for v in (True, np.bool_(True), "1", None, 1j, [1.0]):
        assert not is_real(v) and not is_real(v, numpy_scalars=True)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: positive("a.b", 0.0), r"a\.b must be a finite number > 0, got 0\.0"),
        (lambda: positive("a.b", math.inf), r"> 0, got inf"),
        (lambda: positive("a.b", True), r"> 0, got True"),
        (lambda: nonneg("c", -1e-300), r"c must be a finite number >= 0"),
        (lambda: nonneg("c", math.nan), r">= 0, got nan"),
        (lambda: nonneg("c", np.float32(1.0)), r">= 0, got np\.float32\(1\.0\)"),
        (lambda: real_in("d", 10.5, 0.0, 10.0), r"d must be a finite number in \[0, 10\]"),
        (lambda: real_in("d", 0.0, 0.0, 0.5, lo_open=True), r"in \(0, 0\.5\]"),
        (lambda: real_in("d", 0.5, 0.0, 0.5, hi_open=True), r"in \[0, 0\.5\)"),
        (lambda: real_in("d", -math.inf, lo_open=True), r"d must be a finite number, got"),
        (lambda: integer("n", 2.0, 0), r"n must be an integer >= 0, got 2\.0"),
        (lambda: integer("n", True, 0), r"n must be an integer >= 0, got True"),
        (lambda: integer("n", -1, 0), r"n must be an integer >= 0, got -1"),
    ],
)
def test_rejections_name_the_parameter_and_range(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_accepted_values_come_back_as_python_numbers():
    assert positive("a", 2) == 2.0 and type(positive("a", 2)) is float
    v = nonneg("a", np.float32(0.5), numpy_scalars=True)
    assert v == 0.5 and type(v) is float
    assert real_in("d", 10.0, 0.0, 10.0) == 10.0 and real_in("d", -5.0, -math.inf, 0.0) == -5.0
    assert integer("n", np.int64(3), 1) == 3 and type(integer("n", np.int64(3), 1)) is int


def test_dataclasses_refuse_bools_and_single_precision():
    # bools were numbers to IceParams before the checks were shared
    with pytest.raises(ValueError, match="ice.thickness"):
        sim.IceParams(thickness=True)
    with pytest.raises(ValueError, match="solver.dt"):
        sim.SolverParams(dt=np.float32(0.005))  # would compile a float32 kernel variant
    with pytest.raises(ValueError, match="solver.sort_interval"):
        sim.SolverParams(sort_interval=-1.0)
    sim.SolverParams(dt=np.float64(0.005))


def test_integer_fields_and_concentration():
    for kw in ({"check_every": True}, {"contact_capacity": 2.7}, {"sort_min_floes": -1}):
        with pytest.raises(ValueError, match=f"solver.{next(iter(kw))} must be an integer"):
            sim.SolverParams(**kw)
    for c in (0.0, 0.95, True):
        with pytest.raises(ValueError, match=r"ice.concentration must be a finite number in \(0"):
            sim.IceParams(concentration=c)
