"""The course keeper of PackIceTransit-v0: its laws on synthetic input, and a short transit."""

import math

import numpy as np
import pytest

from agents.course_keeper import INDEX, CourseKeeper, make_policy
from iceship_env.ice_map import IceMapParams
from iceship_env.transit import TRANSIT_OBS_FIELDS, PackIceTransitEnv

#: open pack in a small window, the map inside it
KW = dict(domain=(240.0, 130.0), concentration_range=0.3, thickness_choices=0.4,
          floe_diameter_choices=10.0,
          ice_map=IceMapParams(x_max=100.0, rows=2, cols=2))  # fmt: skip


def _keeper(**kw):
    return CourseKeeper(scales=np.ones(len(TRANSIT_OBS_FIELDS)), **kw)


def _state(**values):
    x = np.zeros(len(TRANSIT_OBS_FIELDS), np.float32)
    for k, v in values.items():
        x[INDEX[k]] = v
    return {"state": x, "ice_map": np.zeros((2, 2, 2), np.float32)}


def test_the_laws_steer_and_drive_the_right_way():
    ck = _keeper()
    prop, rudder = ck(_state(heading_err=0.2))  # bow to port of the course: to starboard
    assert rudder < 0 and prop == 0.0
    ck.reset()
    assert ck(_state(cross_track=30.0))[1] < 0  # to port of the path: steer to starboard
    ck.reset()
    assert ck(_state(r=0.01))[1] < 0  # turning to port: check it
    ck.reset()
    prop, rudder = ck(_state(speed_err=-1.0, speed_cmd=2.0))  # too slow: ahead
    assert prop == pytest.approx(0.4 + 0.01 * 0.0) and rudder == 0.0
    assert ck(_state(speed_err=-1.0))[0] == pytest.approx(0.4 + 0.01 * 1.0)  # the integral
    ck.reset()
    assert ck(_state(speed_err=1.0))[0] == 0.0  # too fast: stop, never astern
    # the crab angle (course over ground minus heading) is steered against
    ck = _keeper(crab_time=0.0)
    assert ck(_state(course_err=0.1, heading_err=0.0))[1] < 0  # set to port: bow to starboard


def test_the_integrators_do_not_wind_up_in_saturation():
    ck = _keeper()
    for _ in range(500):
        prop, rudder = ck(_state(heading_err=1.0, speed_err=-5.0))
        assert prop == 1.0 and rudder == -1.0
    assert ck._int_psi == pytest.approx(0.0) and ck._int_u == pytest.approx(0.0)
    for _ in range(20):  # released, it answers at once
        prop, rudder = ck(_state(heading_err=-0.05, speed_err=0.5))
    assert rudder > 0 and prop == 0.0


def test_from_env_and_by_name():
    env = PackIceTransitEnv(**KW)
    ck = make_policy("course-keeper", env)
    assert ck.lookahead == pytest.approx(200.0) and ck.max_rudder == pytest.approx(
        math.radians(35.0)
    )
    assert ck.scales[INDEX["cross_track"]] == 50.0 and ck.describe()["name"] == "course-keeper"
    with pytest.raises(ValueError, match="unknown transit agent"):
        make_policy("baseline", env)


def test_it_keeps_the_course_and_the_speed_through_open_pack():
    env = PackIceTransitEnv(**KW)
    obs, _ = env.reset(seed=3, options={"commanded_speed": 2.0, "commanded_course": 0.1})
    ck = CourseKeeper.from_env(env)
    ck.reset()
    errs = []
    for k in range(150):
        obs, _, term, _, info = env.step(ck(obs))
        assert not term
        if k >= 90:  # under way
            errs.append((info["speed_error"], info["course_error"], info["cross_track"]))
    e = np.array(errs)
    assert np.abs(e[:, 0]).max() < 0.35  # m/s
    assert np.degrees(np.abs(e[:, 1])).max() < 6.0
    assert np.abs(e[:, 2]).max() < 10.0  # m
    assert info["along_track"] > 150.0
