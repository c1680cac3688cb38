"""The load-aware station keeper's pieces: the MPC, the allocation, the policy."""

import gymnasium as gym
import numpy as np
import pytest

pytest.importorskip("osqp")
pytest.importorskip("scipy")

from policy_checks import assert_replays  # noqa: E402

import iceship_env  # noqa: E402, F401
from agents.allocation import allocate  # noqa: E402
from agents.mpc import (  # noqa: E402
    N_STATE,
    SL_Q,
    SL_T,
    SL_W,
    CondensedMPC,
    MPCWeights,
    build_model,
    lqr,
)
from agents.mpc_keeping import MPCStationKeeper, stiffness_matrix  # noqa: E402
from agents.station_keeping import BaselineController, PlantModel, make_policy  # noqa: E402

SMALL = {"domain": (120.0, 80.0)}
CAP = np.array([300.0e3, 150.0e3, 3.0e6])


def _model(kind="spread"):
    plant = PlantModel.default()
    if kind == "turret":
        k_t, xt = 5.9e4, 22.0
        plant = PlantModel(plant.mass, np.array([k_t, k_t, 0.0]), CAP, k_t * xt, "turret")
    if kind == "dp":
        plant = PlantModel(plant.mass, np.zeros(3), CAP, 0.0, "dp")
    k, xt = stiffness_matrix(plant)
    return build_model(plant.mass, k, CAP, 1.0, 5.0, xt)


@pytest.mark.parametrize("kind", ["spread", "turret", "dp"])
def test_mpc_is_the_lqr_where_no_constraint_binds(kind):
    model = _model(kind)
    w = MPCWeights()
    mpc = CondensedMPC(model, w, horizon=20, max_iter=4000)
    q, r = w.matrices(model)
    k_lqr, _ = lqr(model, q, r)
    z = np.zeros(N_STATE)
    z[SL_Q] = [0.004, -0.003, 2e-5]  # small errors: the plan stays far inside the limits
    z[SL_W] = [1e-4, -2e-4, 1e-6]
    z[SL_T] = [0.02, -0.01, 0.01]
    d = np.tile([0.05, -0.03, 0.02], (20, 1))
    ref = mpc.reference(d)[:N_STATE]
    plan = mpc.solve(z, d)
    assert np.all(np.abs(plan) < 0.5 * model.max_rate)  # no rate limit binds
    u_lqr = -k_lqr @ (z - ref)
    np.testing.assert_allclose(plan[0], u_lqr, rtol=2e-3, atol=1e-6 * np.abs(u_lqr).max())
    # and the closed loop of the model under the MPC settles on the feedforward thrust
    for _ in range(300):
        u = mpc.solve(z, d)[0]
        z = model.A @ z + model.B @ u + model.E @ d[0]
    np.testing.assert_allclose(z[SL_T], -d[0], atol=1e-3)
    assert np.all(np.abs(z[SL_Q]) < 1e-3)


def test_mpc_plan_respects_the_ramp_and_the_thrust_limits():
    model = _model("spread")
    mpc = CondensedMPC(model, MPCWeights(), horizon=30)
    z = np.zeros(N_STATE)
    z[SL_Q] = [3.0, -2.0, 0.05]  # far off: the unconstrained LQR would ask far beyond
    z[SL_T] = [0.9, -0.95, 0.0]
    d = np.tile([-0.8, 0.7, -0.5], (30, 1))
    q, r = MPCWeights().matrices(model)
    k_lqr, _ = lqr(model, q, r)
    assert np.any(np.abs(-k_lqr @ (z - mpc.reference(d)[:N_STATE])) > model.max_rate)
    plan = mpc.solve(z, d)
    assert np.all(np.abs(plan) <= model.max_rate + 1e-4)
    thrust = z[SL_T] + np.cumsum(plan, axis=0) * model.dt
    assert np.all(np.abs(thrust) <= 1.0 + 1e-4)
    assert plan[0, 0] < 0 and plan[0, 1] > 0  # pushing back towards the station


def test_allocation_serves_yaw_first_and_gives_up_sway_on_the_turret():
    xt = 22.0
    # the moment about the turret asked (2.5 MN m) plus the one the sway force makes (150 kN
    # at 22 m: 3.3 MN m) exceed the yaw capacity: sway is cut to what the yaw leaves
    cmd = allocate(np.array([100e3, 150e3, 2.5e6]), CAP, xt)
    mz, fy = cmd[2] * CAP[2], cmd[1] * CAP[1]
    assert mz - xt * fy == pytest.approx(2.5e6)  # the yaw demand is met
    assert cmd[2] == pytest.approx(1.0)
    assert fy == pytest.approx((3.0e6 - 2.5e6) / xt)  # sway given up: 22.7 kN of 150
    assert cmd[0] == pytest.approx(100e3 / CAP[0])  # surge untouched
    # a yaw demand beyond the yaw thrusters alone: the sway force helps turn the ship
    cmd = allocate(np.array([0.0, 100e3, 4.0e6]), CAP, xt)
    assert cmd[2] == pytest.approx(1.0)
    assert cmd[2] * CAP[2] - xt * cmd[1] * CAP[1] == pytest.approx(4.0e6)
    # sway first instead: its demand met, the yaw given up
    cmd = allocate(np.array([100e3, 150e3, 2.5e6]), CAP, xt, priority=(1, 0, 2))
    assert cmd[1] == pytest.approx(1.0) and cmd[2] == pytest.approx(1.0)
    assert cmd[2] * CAP[2] - xt * CAP[1] == pytest.approx(-0.3e6)  # the yaw demand not met


def test_allocation_within_capacity_is_the_demand_and_saturates_by_axis():
    d = np.array([-120e3, 40e3, 0.8e6])
    np.testing.assert_allclose(allocate(d, CAP), d / CAP)
    np.testing.assert_allclose(allocate(d, CAP, 22.0)[:2], d[:2] / CAP[:2])
    np.testing.assert_allclose(allocate(np.array([1e6, -1e6, 1e9]), CAP), [1.0, -1.0, 1.0])
    with pytest.raises(ValueError, match="priority"):
        allocate(d, CAP, priority=(0, 0, 1))
    with pytest.raises(ValueError, match="capacity"):
        allocate(d, np.array([1.0, 0.0, 1.0]))


@pytest.fixture(scope="module")
def env():
    e = gym.make("PackIceShip-v0", max_episode_steps=30, preset="moderate", **SMALL)
    yield e
    e.close()


def _observations(env, n=25, seed=7):
    ctrl = make_policy("baseline-pid-ff", env)
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for _ in range(n - 1):
        obs, *_ = env.step(ctrl(obs))
        out.append(obs)
    return out


def test_registry_names(env):
    assert isinstance(make_policy("baseline", env), MPCStationKeeper)
    ff = make_policy("baseline-pid-ff", env)
    assert type(ff) is BaselineController and ff.name == "baseline-pid-ff"


def test_keeper_is_deterministic_and_bounded(env):
    a, first = assert_replays(lambda: make_policy("baseline", env), _observations(env))
    for x in first:
        assert x.dtype == np.float32 and x.shape == (3,)
        assert np.all(np.abs(x) <= 1.0)
    nan = a(np.full(env.observation_space.shape, np.nan, dtype=np.float32))
    assert np.all(np.isfinite(nan))


def test_heading_setpoint_ignores_the_ships_own_yaw():
    # the same ice drift seen from two headings: the station-frame set-point is the same
    plant = PlantModel(PlantModel.default().mass, np.zeros(3), CAP, 0.0, "dp")
    from agents.station_keeping import DEFAULT_SCALES, I_DRIFT_X, I_DRIFT_Y, I_FX, I_HEAD, N_FIXED

    sp = []
    for head in (0.0, 0.3):
        k = MPCStationKeeper(plant=plant, heading_load=1.0)
        x = np.zeros(N_FIXED + 8)
        drift_station = np.array([-0.3, 0.1])  # the ice comes from ahead, slightly to port
        c, s = np.cos(head), np.sin(head)
        x[I_DRIFT_X] = c * drift_station[0] + s * drift_station[1]
        x[I_DRIFT_Y] = -s * drift_station[0] + c * drift_station[1]
        x[I_HEAD] = head
        x[I_FX] = 3e5
        o = x.copy()
        o[:N_FIXED] = x[:N_FIXED] / DEFAULT_SCALES
        for _ in range(200):
            k(o.astype(np.float32))
        sp.append(k.heading_setpoint)
    assert sp[0] == pytest.approx(sp[1], abs=1e-4)
    assert sp[0] == pytest.approx(np.arctan2(-0.1, 0.3), abs=0.02)


def _turret_cycle(name, duration=400.0, tail=200.0, seed=2**31):
    e = gym.make("PackIceShip-v0", preset="calm", mooring="turret",
                 max_episode_steps=int(duration))  # fmt: skip
    pol = make_policy(name, e)
    obs, _ = e.reset(seed=seed)
    pol.reset()
    sway, head, off = [], [], []
    while True:
        obs, _, term, trunc, info = e.step(pol(obs))
        sway.append(float(info["command"][1]))
        head.append(float(info["heading_error"]))
        off.append(float(info["offset"]))
        if term or trunc:
            break
    e.close()
    n = int(tail / e.unwrapped.dt)
    sway, head = np.array(sway[-n:]), np.array(head[-n:])
    return np.ptp(sway), np.ptp(head), max(off[-n:])


def test_turret_calm_has_no_limit_cycle():
    # the PID with feedforward swings its sway thrust between +-0.8 and the turret by ~1 m
    ptp_sway_ff, _, off_ff = _turret_cycle("baseline-pid-ff")
    assert ptp_sway_ff > 0.8 and off_ff > 0.5
    ptp_sway, ptp_head, off = _turret_cycle("baseline")
    assert ptp_sway < 0.2 and ptp_head < 0.02 and off < 0.1
