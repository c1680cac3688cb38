"""The env's default DEM step: the coarsest divisor of the control step within the limits."""

import math

import gymnasium as gym
import pytest

import iceship_env  # noqa: F401  (registers the envs)
import sim
from iceship_env.env import (
    DEFAULT_DEM_DT_MAX,
    PAPER_DEM_DT,
    default_dem_dt,
    lightest_time_step_limit,
)
from sim.study.experiments import bow_impact


def test_default_dem_dt_is_the_coarsest_divisor_within_both_limits():
    assert default_dem_dt(1.0, 1.0) == DEFAULT_DEM_DT_MAX == 0.02
    assert default_dem_dt(1.0, 0.0201) == 0.02
    # 1 / 0.0177 = 56.5: 57 substeps
    assert default_dem_dt(1.0, 0.0177) == pytest.approx(1.0 / 57, rel=0, abs=0)
    assert default_dem_dt(0.5, 1.0, dt_max=0.03) == pytest.approx(0.5 / 17)
    for control_dt, lim in ((1.0, 0.013), (2.0, 0.0251), (0.3, 0.007), (1.0, 0.02)):
        dt = default_dem_dt(control_dt, lim)
        n = round(control_dt / dt)
        assert abs(control_dt / dt - n) < 1e-9 and dt <= min(lim, DEFAULT_DEM_DT_MAX)
        assert control_dt / (n - 1) > min(lim, DEFAULT_DEM_DT_MAX)  # one substep fewer: too coarse


def test_lightest_limit_is_the_minimum_over_the_choices_and_the_scenario_limit():
    contact = sim.ContactParams()
    lims = {
        (h, d): sim.ice_time_step_limit(sim.IceParams(thickness=h, floe_diameter=d), contact)
        for h in (0.4, 0.6, 0.8)
        for d in (5.0, 6.0)
    }
    assert lightest_time_step_limit((0.4, 0.6, 0.8), (5.0, 6.0)) == min(lims.values())
    assert min(lims, key=lims.get) == (0.4, 5.0)  # the thinnest, smallest floe
    # the scenario's own limit is the same function of its ice and contact
    sc = sim.Scenario.paper_reference()
    assert sim.time_step_limit(sc) == lightest_time_step_limit(0.6, 5.0)
    # T_c = pi sqrt(m / (2 K_n)) of two reference floes, over 10
    m = sim.ice.floe.floe_mass(*(float(x[0]) for x in sc.ice.class_radii()), sc.ice.density)
    t_c = math.pi * math.sqrt(0.5 * m / contact.normal_stiffness)
    assert lims[(0.6, 5.0)] == pytest.approx(t_c / 10)


@pytest.mark.parametrize("preset", ["calm", "moderate", "severe"])
def test_every_preset_gets_20_ms(preset):
    env = gym.make("PackIceShip-v0", preset=preset).unwrapped
    assert env.dem_dt == 0.02 and env.substeps == 50 and env.dt == 1.0


def test_paper_keeps_5_ms_and_an_explicit_step_is_kept():
    assert gym.make("PackIceShip-v0", scenario="paper").unwrapped.dem_dt == PAPER_DEM_DT
    env = gym.make("PackIceShip-v0", dem_dt=0.01).unwrapped
    assert env.dem_dt == 0.01 and env.substeps == 100 and not env.dem_dt_auto


def test_thin_floes_get_a_finer_step():
    env = gym.make("PackIceShip-v0", thickness_choices=(0.2, 0.6)).unwrapped
    lim = lightest_time_step_limit(0.2, (5.0, 6.0))
    assert lim < 0.02 and env.dem_dt <= lim and env.dem_dt == default_dem_dt(1.0, lim)


def test_lighter_floes_at_reset_than_the_step_admits_raise_naming_dem_dt():
    env = gym.make("PackIceShip-v0").unwrapped
    with pytest.raises(ValueError, match=r"dem_dt <= 0\.01\d+ s"):
        env.reset(seed=0, options={"thickness": 0.2})
    with pytest.raises(ValueError, match="control_dt"):
        gym.make("PackIceShip-v0", dem_dt=0.03, control_dt=1.0)


@pytest.mark.parametrize("thickness", [0.6, 0.4])
def test_default_step_bow_impact_agrees_with_half_of_it(thickness):
    """A floe's bow impact peak at the env's default 20 ms within 1 % of 10 ms."""
    peaks = []
    for dt in (DEFAULT_DEM_DT_MAX, DEFAULT_DEM_DT_MAX / 2):
        sc = sim.Scenario.paper_reference(thickness=thickness, dt=dt)
        peak, s = bow_impact(sc.replace(water=sim.WaterParams(current=(0.4, 0.0))), 1)
        assert s.max_overlap < 0.3 * thickness / 2  # the impact resolved, no deep overlap
        peaks.append(peak[0])
    assert peaks[0] > 1e4  # the floe did hit the bow
    assert peaks[0] == pytest.approx(peaks[1], rel=0.01)
