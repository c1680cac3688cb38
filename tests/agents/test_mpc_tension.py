"""The MPC's line-tension term: the linearised tension, the term's effect, the unchanged MPC."""

import json
import math
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

pytest.importorskip("osqp")
pytest.importorskip("scipy")

from policy_checks import assert_replays  # noqa: E402

import iceship_env  # noqa: E402, F401
from agents.mpc import N_STATE, SL_Q, SL_T, CondensedMPC, MPCWeights, build_model  # noqa: E402
from agents.mpc_keeping import MPCStationKeeper, stiffness_matrix  # noqa: E402
from agents.mpc_tension import (  # noqa: E402
    TensionMPC,
    line_linearisation,
    line_model_from_env,
    line_tensions,
)
from agents.station_keeping import PlantModel, make_policy  # noqa: E402
from sim.ship.mooring import mooring_load  # noqa: E402

DATA = Path(__file__).parent / "data" / "mpc_actions.json"


@pytest.fixture(scope="module")
def envs():
    out = {
        m: gym.make("PackIceShip-v0", preset="severe", mooring=m)
        for m in ("spread", "turret", "dp")
    }
    yield out
    for e in out.values():
        e.close()


def _kernel_tensions(lines, q, frame_heading, heading_offset):
    c, s = math.cos(frame_heading), math.sin(frame_heading)
    eta = np.array([c * q[0] - s * q[1], s * q[0] + c * q[1], heading_offset + q[2]])
    t = np.empty(lines.n_lines)
    mooring_load(eta, lines.anchors, lines.fairleads, lines.length0, lines.pretension,
                 lines.stiffness, lines.depth, t)  # fmt: skip
    return t


@pytest.mark.parametrize(
    "q, h0, off",
    [
        ((0.0, 0.0, 0.0), 0.0, 0.0),
        ((-2.1, 0.8, 0.03), 0.03, 0.0),
        ((3.5, -2.4, -0.08), -0.08, 0.0),
        ((1.2, 1.9, 0.05), 0.4, 0.35),
    ],
)
@pytest.mark.parametrize("mooring", ["spread", "turret"])
def test_linearised_tension_is_the_mooring_models(envs, mooring, q, h0, off):
    lines = line_model_from_env(envs[mooring])
    q = np.array(q)
    t, jac = line_linearisation(lines, q, h0, off)
    np.testing.assert_allclose(t, _kernel_tensions(lines, q, h0, off), rtol=1e-12)
    np.testing.assert_array_equal(line_tensions(lines, q, h0, off), t)
    fd = np.empty_like(jac)
    for j in range(3):
        e = np.zeros(3)
        e[j] = 1e-5
        fd[:, j] = (
            _kernel_tensions(lines, q + e, h0, off) - _kernel_tensions(lines, q - e, h0, off)
        ) / 2e-5
    for j in range(3):  # each column against its own scale (N/m against N/rad)
        scale = np.abs(jac[:, j]).max()
        assert scale > 0
        np.testing.assert_allclose(fd[:, j], jac[:, j], rtol=0, atol=1e-6 * scale)


def test_a_slack_line_has_no_tension_and_no_gradient(envs):
    lines = line_model_from_env(envs["spread"])
    t, jac = line_linearisation(lines, np.array([9.0, 9.0, 0.0]), 0.0)  # towards anchor 0
    assert t[0] == 0.0 and np.all(jac[0] == 0.0) and t[2] > lines.pretension


def test_line_model_only_where_there_are_lines(envs):
    assert line_model_from_env(envs["dp"]) is None
    assert line_model_from_env(envs["spread"]).n_lines == 4
    spread = make_policy("baseline", envs["spread"])
    assert isinstance(spread.mpc, TensionMPC) and spread.describe()["tension_term"]
    for m in ("turret", "dp"):  # the term is on the spread mooring only
        k = make_policy("baseline", envs[m])
        assert k.lines is None and type(k.mpc) is CondensedMPC


def _observations(n_obs, n=40, seed=3):
    """Synthetic observations (a smooth random walk in the scaled entries; radar in [0, 1])."""
    rng = np.random.default_rng(seed)
    base = np.zeros(n_obs)
    out = []
    for _ in range(n):
        base = 0.9 * base + rng.normal(0.0, 0.08, n_obs)
        o = base.copy()
        o[20:] = np.clip(0.5 + o[20:], 0.0, 1.0)
        out.append(o.astype(np.float32))
    return out


@pytest.mark.parametrize("mooring", ["spread", "turret", "dp"])
def test_without_the_term_the_actions_are_the_mpcs_of_before(envs, mooring):
    """Weight 0 on the spread mooring, and turret and dp (no term): bitwise the MPC without it."""
    env = envs[mooring]
    kw = {"tension_weight": 0.0} if mooring == "spread" else {}
    keeper = make_policy("baseline", env, **kw)
    assert type(keeper.mpc) is CondensedMPC
    golden = json.loads(DATA.read_text())[mooring]
    got = [keeper(o).tolist() for o in _observations(env.observation_space.shape[0])]
    assert got == golden


def test_the_term_changes_the_spread_actions(envs):
    env = envs["spread"]
    keeper = make_policy("baseline", env)
    got = [keeper(o).tolist() for o in _observations(env.observation_space.shape[0])]
    assert got != json.loads(DATA.read_text())["spread"]


def test_the_term_lowers_the_predicted_peak_tension(envs):
    """Surge and sway thrust saturated against the load: the term turns the ship (yaw thrust)
    so that the two loaded bow lines share the load, and the predicted peak drops."""
    lines = line_model_from_env(envs["spread"])
    plant = PlantModel.default()
    k, xt = stiffness_matrix(plant)
    model = build_model(plant.mass, k, plant.capacity, 1.0, 5.0, xt)
    w = MPCWeights()
    base = CondensedMPC(model, w, 30, max_iter=4000)
    term = TensionMPC(model, w, 30, max_iter=4000, n_lines=4, pretension=lines.pretension,
                      tension_max=1.0e3)  # fmt: skip
    z = np.zeros(N_STATE)
    q0 = np.array([-2.0, -1.0, 0.0])  # pushed aft and to starboard: the bow-port line the peak
    z[SL_Q] = q0
    z[SL_T] = [1.0, 1.0, 0.0]  # full surge and sway thrust ...
    # ... and the load that the mooring holds at this offset on top of it: an equilibrium
    d = np.tile([-1.0 - k[0, 0] * 2.0 / plant.capacity[0],
                 -1.0 - k[1, 1] * 1.0 / plant.capacity[1], 0.0], (30, 1))  # fmt: skip
    t, jac = line_linearisation(lines, q0, 0.0)
    assert np.argmax(t) == 0
    u_term = term.solve_with_tension(z, d, t, jac)
    u_base = base.solve(z, d)
    c, g = term.tension_rows(z, d, t, jac)  # every line, at the sampled steps
    pred_base = (c + g @ u_base.reshape(-1)).max(axis=1)
    pred_term = (c + g @ u_term.reshape(-1)).max(axis=1)
    np.testing.assert_allclose(pred_base, t.max(), rtol=1e-3)  # the base plan holds still
    assert pred_term.max() <= pred_base.max() + 1.0  # never higher
    late = term.steps >= 15  # once the yaw has turned the ship
    assert pred_term[late].max() < pred_base[late].max() - 10.0e3, (pred_term, pred_base)
    act = term.active_lines(t)  # the bow pair: the most loaded lines now
    assert sorted(act.tolist()) == [0, 3]
    np.testing.assert_allclose(term.last_peak, (c[:, act] + g[:, act] @ u_term.reshape(-1)).max(1))
    assert np.all(np.abs(u_term) <= model.max_rate + 1e-5)  # and the plan keeps the limits


def test_keeper_with_the_term_is_deterministic(envs):
    env = envs["spread"]
    obs = _observations(env.observation_space.shape[0])
    _, first = assert_replays(lambda: make_policy("baseline", env), obs)
    for x in first:
        assert x.dtype == np.float32 and np.all(np.abs(x) <= 1.0)


@pytest.mark.parametrize(
    "kw",
    [
        {"n_lines": 0},
        {"tension_max": 0.0},
        {"tension_weight": -1.0},
        {"stride": 0},
        {"n_active": 5},
    ],
)
def test_bad_parameters_name_themselves(kw):
    plant = PlantModel.default()
    k, xt = stiffness_matrix(plant)
    model = build_model(plant.mass, k, plant.capacity, 1.0, 5.0, xt)
    args = {"n_lines": 4, "pretension": 2e5, "tension_max": 3e3, **kw}
    with pytest.raises(ValueError, match=next(iter(kw))):
        TensionMPC(model, MPCWeights(), 10, **args)
    if "tension_weight" in kw:
        with pytest.raises(ValueError, match="tension_weight"):
            MPCStationKeeper(tension_weight=-1.0)
