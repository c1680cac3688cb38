"""A saved state is checked key by key; a step never returns a non-finite load or ship state."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import sim
from sim.ship.mooring import MooringParams
from sim.ship.vessel import VesselParams
from sim.step.state_check import check_state, finite_copy, nonfinite_quantity
from sim.step.world_step import LOAD_COLUMNS, LOAD_SLICES


def _ship_without_ice(**vessel):
    sc = sim.Scenario.paper_reference(dt=0.005)
    return sc.replace(vessel=VesselParams(**vessel), n_floes=0)


@pytest.fixture(scope="module")
def saved():
    """A spread-moored ship and two floes pressed together, stepped, and its state."""
    from sim.ice.hydro import level_draft

    sc = sim.Scenario.paper_reference().replace(vessel=VesselParams())
    R, r = 2.2, 0.3  # the paper's floes: D = 5 m, H = 0.6 m
    z = r - level_draft(R, r, sc.ice.density, sc.water.density)
    pos = np.array([[20.0, 10.0, z], [20.0 + 2 * (R + r) - 0.02, 10.0, z], [40.0, 10.0, z]])
    vel = np.array([[0.2, 0.0, 0.0], [-0.2, 0.0, 0.0], [0.0, 0.1, 0.0]])
    s = sim.Simulation(sc, positions=pos, velocities=vel)
    s.step(4)
    st = s.get_state()
    assert len(st["contact_i"]) > 0  # the floes are in contact: the indices are exercised
    return sc, st


def _with(state, key, value):
    st = dict(state)
    if isinstance(key, tuple):
        st[key[0]] = dict(st[key[0]], **{key[1]: value})
    else:
        st[key] = value
    return st


def _nan_at(a, index=0):
    a = np.array(a, dtype=np.float64, copy=True)
    a.reshape(-1)[index] = np.nan
    return a


@pytest.mark.parametrize(
    "key, name",
    [
        ("current", "current"),
        ("hull_ref", "hull_ref"),
        ("hull_vel", "hull_vel"),
        ("hull_quat", "hull_quat"),
        ("hull_omega", "hull_omega"),
        ("current_accel", "current_accel"),
        ("contact_ft", "contact_ft"),
        ("hull_ft", "hull_ft"),
        ("stats", "stats"),
        ("last", "last"),
        ("pos", "pos"),
        ("vel", "vel"),
        (("vessel", "eta"), "eta"),
        (("vessel", "nu"), "nu"),
        (("vessel", "tension"), "tension"),
    ],
)
def test_from_state_refuses_a_nan_in_any_key(saved, key, name):
    sc, st = saved
    base = st[key[0]][key[1]] if isinstance(key, tuple) else st[key]
    with pytest.raises(ValueError, match=rf"\['{name}'\] must be finite"):
        sim.Simulation.from_state(sc, _with(st, key, _nan_at(base)))


@pytest.mark.parametrize("key", ["contact_i", "contact_j"])
def test_from_state_refuses_contact_indices_out_of_range(saved, key):
    sc, st = saved
    bad = np.array(st[key], copy=True)
    bad[-1] = 10**9
    with pytest.raises(ValueError, match=rf"{key}'\] must hold floe indices in \[0, "):
        sim.Simulation.from_state(sc, _with(st, key, bad))
    with pytest.raises(ValueError, match=rf"{key}'\] must be a 1-D array of integers"):
        sim.Simulation.from_state(sc, _with(st, key, np.asarray(st[key], dtype=float)))


def test_from_state_refuses_bad_shapes_counts_and_orders(saved):
    sc, st = saved
    with pytest.raises(ValueError, match=r"'current'\] must have shape \(3,\)"):
        sim.Simulation.from_state(sc, _with(st, "current", np.zeros(2)))
    with pytest.raises(ValueError, match=r"'quat'\] must have shape"):
        sim.Simulation.from_state(sc, _with(st, "quat", st["quat"][:-1]))
    with pytest.raises(ValueError, match=r"'contact_ft'\] must have shape"):
        sim.Simulation.from_state(sc, _with(st, "contact_ft", st["contact_ft"][:-1]))
    with pytest.raises(ValueError, match="same length"):
        sim.Simulation.from_state(sc, _with(st, "contact_j", st["contact_j"][:-1]))
    swapped = _with(st, "contact_i", st["contact_j"])
    swapped["contact_j"] = st["contact_i"]
    with pytest.raises(ValueError, match="below"):
        sim.Simulation.from_state(sc, swapped)
    with pytest.raises(ValueError, match="step_count"):
        sim.Simulation.from_state(sc, _with(st, "step_count", -1))
    with pytest.raises(ValueError, match="dtype"):
        sim.Simulation.from_state(sc, _with(st, "hull_ref", np.array(["a", "b", "c"])))
    with pytest.raises(ValueError, match=r"'vessel'\]\['tension'\] must have shape \(\d+,\)"):
        sim.Simulation.from_state(sc, _with(st, ("vessel", "tension"), np.zeros(1)))
    with pytest.raises(ValueError, match="floe_ids"):
        ids = np.zeros(len(st["pos"]), np.int64)
        sim.Simulation.from_state(sc, _with(st, "floe_ids", ids))


def test_a_valid_state_still_restores_bitwise(saved):
    sc, st = saved
    check_state(st)
    a = sim.Simulation.from_state(sc, st)
    b = sim.Simulation.from_state(sc, st)
    assert np.array_equal(a.step(5), b.step(5))


def test_finite_copy_passes_the_check_of_a_broken_state(saved):
    _, st = saved
    broken = _with(st, "hull_ref", _nan_at(st["hull_ref"]))
    broken = _with(broken, ("vessel", "eta"), _nan_at(st["vessel"]["eta"]))
    broken["quat"] = _nan_at(st["quat"])
    check_state(finite_copy(broken))


def test_nonfinite_quantity_names_the_quantity():
    rows = np.zeros((4, LOAD_COLUMNS))
    assert nonfinite_quantity(rows, None) is None
    rows[2, LOAD_SLICES["force"]] = (0.0, np.inf, 0.0)
    assert nonfinite_quantity(rows, None) == "the hull's ice force"
    rows[:] = 0.0
    rows[1, LOAD_SLICES["max_tension"]] = np.nan
    assert nonfinite_quantity(rows, None) == "the largest line tension"
    sc = _ship_without_ice()
    s = sim.Simulation(sc, positions=np.zeros((0, 3)))
    s._vessel.nu[2] = np.nan
    assert nonfinite_quantity(np.zeros((0, LOAD_COLUMNS)), s._vessel) == "vessel nu"


def test_a_nan_ship_state_fails_the_step_naming_it():
    s = sim.Simulation(_ship_without_ice(), positions=np.zeros((0, 3)))
    s.step(2)
    s._vessel.eta[0] = np.nan
    with pytest.raises(sim.SimulationError, match="vessel eta is not finite") as e:
        s.step(3)
    assert e.value.reason == "nonfinite"
    with pytest.raises(sim.SimulationError, match="failed earlier"):
        s.step(1)
    copy = pickle.loads(pickle.dumps(s))  # a failed ship simulation unpickles, still failed
    assert np.isnan(copy.vessel_state().eta[0])
    with pytest.raises(sim.SimulationError, match="failed earlier"):
        copy.step(1)


def test_a_ship_of_one_kilogram_fails_instead_of_going_nan():
    # the reproducer: no ice, a 1 kg ship under full thrust goes to NaN within a step
    dp = MooringParams(kind="dp")
    sc = _ship_without_ice(mass=1.0, izz=1.0, mooring=dp)
    s = sim.Simulation(sc, positions=np.zeros((0, 3)))
    s.set_thrust_command(np.ones(3))
    with pytest.raises(sim.SimulationError, match="is not finite"):
        for _ in range(20):
            s.step(200)


def test_contact_warm_is_checked(saved):
    sc, st = saved
    warm = np.asarray(st["contact_warm"])
    assert warm.shape == (len(st["contact_i"]), 4)
    with pytest.raises(ValueError, match="contact_warm"):
        sim.Simulation.from_state(sc, _with(st, "contact_warm", _nan_at(warm)))
    bad = np.array(warm, copy=True)
    bad[0, 0] = 7.0
    with pytest.raises(ValueError, match="warm circle"):
        sim.Simulation.from_state(sc, _with(st, "contact_warm", bad))
    with pytest.raises(ValueError, match="contact_warm"):
        sim.Simulation.from_state(sc, _with(st, "contact_warm", warm[:, :3]))


def test_a_state_saved_before_the_propulsion_fields_restores(saved):
    from sim.step.state_check import LATER_VESSEL_FIELDS

    sc, st = saved
    old = {k: v for k, v in st["vessel"].items() if k not in LATER_VESSEL_FIELDS}
    s = sim.Simulation.from_state(sc, _with(st, "vessel", old))
    ref = sim.Simulation.from_state(sc, st)
    assert np.array_equal(s.step(3), ref.step(3))
    with pytest.raises(ValueError, match="state\\['vessel'\\]"):
        sim.Simulation.from_state(
            sc, _with(st, "vessel", {k: v for k, v in old.items() if k != "eta"})
        )
