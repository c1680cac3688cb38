"""Residual RL on the Dict-observation envs: navigation (straight, planner) and transit.

The composer of :mod:`agents.residual` adds the base command under ``"base_action"``; a
zero residual is the base agent bit for bit; a tiny run trains, resumes and evaluates
through :class:`agents.evaluate.SB3Agent` with the residual as in training; the shipped
policy (``--agent pretrained``) resolves by the env.
"""

import importlib.util
import json

import gymnasium as gym
import numpy as np
import pytest

import iceship_env  # noqa: F401
from agents.cli import main
from agents.residual import (
    ALL_RESIDUAL_BASES,
    BASE_ACTION_KEY,
    NOMINAL_SPEED_KEY,
    RESIDUAL_BASES,
    RESIDUAL_BASES_BY_ENV,
    PolicyInput,
    ResidualAction,
    check_residual,
    policy_space,
    wrap_env,
)
from agents.tasks import ENV_IDS, NAVIGATION_ENV, TRANSIT_ENV

needs_sb3 = pytest.mark.skipif(
    importlib.util.find_spec("stable_baselines3") is None,
    reason="stable-baselines3 is not installed (pip install -e .[train])",
)

NAV = {"preset": "calm", "max_episode_steps": 30}


def _nav(**kw):
    return gym.make(NAVIGATION_ENV, **{**NAV, **kw})


def test_bases_table_covers_every_env_and_keeps_the_ship_bases():
    from agents.cli import RESIDUAL_BASES_BY_ENV as CLI_TABLE
    from agents.tasks import task

    assert RESIDUAL_BASES_BY_ENV["PackIceShip-v0"] == RESIDUAL_BASES == ("baseline-pid-ff", "pid")
    assert set(RESIDUAL_BASES_BY_ENV) == set(ENV_IDS)
    assert CLI_TABLE == RESIDUAL_BASES_BY_ENV
    from agents.residual import SETPOINT_BASES

    for env_id, bases in RESIDUAL_BASES_BY_ENV.items():
        # each base is a classical agent, or the setpoints of one
        assert {SETPOINT_BASES.get(b, b) for b in bases} <= set(task(env_id).agents)
    assert set(ALL_RESIDUAL_BASES) == {b for v in RESIDUAL_BASES_BY_ENV.values() for b in v}


@pytest.mark.parametrize(
    "base, env_id",
    [("pid", NAVIGATION_ENV), ("course-keeper", NAVIGATION_ENV), ("straight", TRANSIT_ENV),
     ("straight", "PackIceShip-v0")],
)  # fmt: skip
def test_wrong_base_for_the_env_names_the_valid_ones(base, env_id):
    valid = RESIDUAL_BASES_BY_ENV[env_id]
    with pytest.raises(ValueError, match=rf"residual for {env_id} must be one of .*{valid[0]}"):
        check_residual(base, 0.5, 1, env_id)


def test_frame_stack_is_the_ship_only():
    with pytest.raises(ValueError, match="frame_stack applies to PackIceShip-v0 only"):
        check_residual("straight", 0.5, 2, NAVIGATION_ENV)


def test_cli_refuses_a_wrong_base_for_the_env(tmp_path, capsys):
    rc = main(["train", "--env", NAVIGATION_ENV, "--residual", "pid", "--out", str(tmp_path / "n")])
    err = capsys.readouterr().err
    bases = "('straight', 'planner', 'straight-setpoint', 'straight-speed')"
    assert rc == 2 and f"must be one of {bases}" in err
    rc = main(["train", "--env", TRANSIT_ENV, "--residual", "baseline-pid-ff", "--out",
               str(tmp_path / "t")])  # fmt: skip
    assert rc == 2 and "('course-keeper',)" in capsys.readouterr().err
    rc = main(["train", "--env", NAVIGATION_ENV, "--frame-stack", "2", "--out",
               str(tmp_path / "f")])  # fmt: skip
    assert rc == 2 and "frame_stack applies to PackIceShip-v0 only" in capsys.readouterr().err


def test_default_episode_steps_per_env():
    from agents.train import TrainConfig, check_config, default_episode_steps

    assert default_episode_steps("PackIceShip-v0") == 200
    assert default_episode_steps(TRANSIT_ENV) == gym.spec(TRANSIT_ENV).max_episode_steps == 600
    assert default_episode_steps(NAVIGATION_ENV) == 1500
    for env_id, want in (("PackIceShip-v0", 200), (NAVIGATION_ENV, 1500)):
        cfg = TrainConfig(env_id=env_id)
        check_config(cfg)
        assert cfg.make_kwargs()["max_episode_steps"] == want
    assert (
        TrainConfig(env_id=NAVIGATION_ENV, max_episode_steps=7).make_kwargs()["max_episode_steps"]
        == 7
    )


@pytest.mark.parametrize("env_id, base", [(NAVIGATION_ENV, "straight"), (TRANSIT_ENV,
                                          "course-keeper")])  # fmt: skip
def test_dict_space_has_base_action(env_id, base):
    env = wrap_env(gym.make(env_id, max_episode_steps=3), residual=base, residual_scale=0.5)
    raw = env.unwrapped.observation_space
    sp = env.observation_space
    assert isinstance(sp, gym.spaces.Dict)
    assert set(sp.spaces) == set(raw.spaces) | {BASE_ACTION_KEY}
    ba = sp[BASE_ACTION_KEY]
    assert ba.shape == (2,) and ba.dtype == np.float32
    assert np.all(ba.low == -1.0) and np.all(ba.high == 1.0)
    assert env.action_space.shape == (2,)
    obs, _ = env.reset(seed=4)
    assert sp.contains(obs)
    obs, *_ = env.step(np.zeros(2, np.float32))
    assert sp.contains(obs)
    with pytest.raises(ValueError, match="base_action"):
        policy_space(sp, 2)  # not twice


@pytest.mark.parametrize("base", ["straight", "planner", "straight-setpoint", "straight-speed"])
def test_zero_residual_is_the_base_agent_bitwise(base):
    """pi == 0: the training wrapper and the evaluation composer act as the base agent.

    On a command base ``"base_action"`` is the base's command for this observation; on a
    setpoint base (``straight-setpoint``: the agent ``straight``) the last command sent.
    """
    from agents.navigation import make_policy
    from agents.residual import SETPOINT_BASES

    on_setpoints = base in SETPOINT_BASES
    base_env, wrapped, raw = _nav(), ResidualAction(_nav(), base, 0.5), _nav()
    ctrl = make_policy(SETPOINT_BASES.get(base, base), base_env)
    pin = PolicyInput(raw, base, 0.5, 1)
    ctrl.reset()
    pin.reset()
    o1, _ = base_env.reset(seed=11)
    o2, _ = wrapped.reset(seed=11)
    o3, _ = raw.reset(seed=11)
    assert wrapped.observation_space.contains(o2)
    n_policy = {"straight-speed": 1}.get(base, 2)
    assert wrapped.action_space.shape == (n_policy,)
    zero, last = np.zeros(n_policy, np.float32), np.zeros(2, np.float32)
    steps, t1, t2 = 0, False, False
    while not (t1 or t2):
        a = ctrl(o1)
        seen = pin.observe(o3)
        for k in o1:
            np.testing.assert_array_equal(o2[k], o1[k])
            np.testing.assert_array_equal(seen[k], o1[k])
        want = last if on_setpoints else a
        np.testing.assert_array_equal(o2[BASE_ACTION_KEY], want)
        np.testing.assert_array_equal(seen[BASE_ACTION_KEY], want)
        if on_setpoints:  # the preset's U_0, which the speed action scales
            u0 = np.float32(base_env.unwrapped.navigation.target_speed)
            np.testing.assert_array_equal(o2[NOMINAL_SPEED_KEY], [u0])
            np.testing.assert_array_equal(seen[NOMINAL_SPEED_KEY], [u0])
        else:
            assert NOMINAL_SPEED_KEY not in o2 and NOMINAL_SPEED_KEY not in seen
        cmd = pin.command(zero)
        np.testing.assert_array_equal(cmd, a)
        o1, r1, t1, t2, _ = base_env.step(a)
        o2, r2, *_, info = wrapped.step(zero)
        o3, r3, *_ = raw.step(cmd)
        np.testing.assert_array_equal(info["command"], a)
        assert r1 == r2 == r3
        last, steps = a, steps + 1
    assert steps == 30


@pytest.mark.slow
@needs_sb3
@pytest.mark.parametrize("base", ["straight", "straight-setpoint", "straight-speed"])
def test_train_resume_evaluate_and_pretrained_navigation(tmp_path, monkeypatch, base):
    from agents import evaluate as ev_mod
    from agents.evaluate import SB3Agent, make_agent
    from agents.navigation_task import run_navigation_episode
    from agents.train import export_policy, load_evaluations

    out = tmp_path / "run"
    hp = {"n_steps": 64, "batch_size": 32, "n_epochs": 1, "policy_kwargs": {"net_arch": [16]}}
    args = ["train", "--env", NAVIGATION_ENV, "--residual", base, "--residual-scale",
            "0.4", "--algo", "ppo", "--timesteps", "128", "--max-episode-steps", "16",
            "--preset", "calm", "--eval-freq", "64", "--eval-episodes", "1",
            "--checkpoint-freq", "64", "--hyperparams", json.dumps(hp), "--out", str(out),
            "--no-progress-bar"]  # fmt: skip
    assert main(args) == 0
    saved = json.loads((out / "config.json").read_text())
    assert saved["residual"] == base and saved["residual_scale"] == 0.4
    assert saved["max_episode_steps"] == 16 and saved["env_id"] == NAVIGATION_ENV
    stats = json.loads((out / "vecnormalize.json").read_text())
    assert BASE_ACTION_KEY in stats["norm_obs_keys"] and BASE_ACTION_KEY in stats["obs_rms"]
    # resumed from the checkpoint at 128 (--resume works with the residual)
    assert main(["train", "--resume", str(out), "--timesteps", "192", "--no-progress-bar"]) == 0
    ev = load_evaluations(out)
    assert ev["timesteps"].tolist() == [64, 128, 192]
    # the checkpoint at 192 is the policy validated at 192: the evaluation agent (config.json
    # beside it: the residual on its base) reproduces that return bit for bit
    env = _nav(max_episode_steps=16)
    agent = make_agent(str(out / "checkpoints" / "ppo_192_steps.zip"), env)
    assert isinstance(agent, SB3Agent) and agent.residual == base
    assert agent.residual_scale == 0.4
    seed = json.loads((out / "config.json").read_text())["validation_seeds"][0]
    m = run_navigation_episode(env, agent, seed)["metrics"]
    assert m["episode_return"] == ev["results"][-1][0]
    # iceship evaluate --agent <run dir> and <model.zip>
    for i, a in enumerate((out, out / "model.zip")):
        rc = main(["evaluate", "--env", NAVIGATION_ENV, "--agent", str(a), "--episodes", "1",
                   "--max-steps", "4", "--preset", "calm", "--out", str(tmp_path / f"ev{i}"),
                   "--no-plots", "--quiet"])  # fmt: skip
        assert rc == 0
        got = json.loads((tmp_path / f"ev{i}" / "metrics.json").read_text())
        assert got["config"]["env"] == NAVIGATION_ENV
        assert got["controller"]["residual"] == base
    # a residual model refuses an env its base does not act in
    with pytest.raises(ValueError, match=f"residual for {TRANSIT_ENV} must be one of"):
        SB3Agent(out / "model.zip", gym.make(TRANSIT_ENV, max_episode_steps=3))
    # --agent pretrained resolves by the env
    shipped = tmp_path / "pretrained"
    export_policy(out / "model.zip", shipped / NAVIGATION_ENV)
    monkeypatch.setattr(ev_mod, "PRETRAINED_DIR", shipped)
    p = make_agent("pretrained", env)
    assert isinstance(p, SB3Agent) and p.path == shipped / NAVIGATION_ENV / "model.zip"
    assert p.residual == base
    with pytest.raises(ValueError, match=f"no policy shipped for {TRANSIT_ENV}"):
        make_agent("pretrained", gym.make(TRANSIT_ENV, max_episode_steps=3))
    with pytest.raises(ValueError, match="no policy shipped for PackIceShip-v0"):
        make_agent("pretrained", gym.make("PackIceShip-v0", max_episode_steps=3))


def test_ship_pretrained_stays_where_it_is():
    from agents.evaluate import PRETRAINED_DIR, pretrained_model

    if not (PRETRAINED_DIR / "model.zip").is_file():
        pytest.skip("no shipped station-keeping policy")
    assert pretrained_model() == pretrained_model("PackIceShip-v0") == PRETRAINED_DIR / "model.zip"


def test_presets_across_the_vector_env():
    """Env k takes presets[k mod len]; validation runs each preset's own seeds."""
    from agents.train import TrainConfig, _validation_episodes, check_config
    from iceship_env.seeds import validation_seeds

    cfg = TrainConfig(env_id=NAVIGATION_ENV, n_envs=4, presets=("moderate", "severe"),
                      eval_episodes=2)  # fmt: skip
    check_config(cfg)
    assert [cfg.make_kwargs(k)["preset"] for k in range(4)] == ["moderate", "severe"] * 2
    assert cfg.make_kwargs()["preset"] == "moderate"
    assert _validation_episodes(cfg) == [(0, s) for s in validation_seeds("moderate", 2)] + [
        (1, s) for s in validation_seeds("severe", 2)
    ]
    bad = [
        dict(n_envs=3, presets=("moderate", "severe")),
        dict(n_envs=2, presets=("moderate", "moderate")),
        dict(n_envs=2, presets=("moderate", "stormy")),
        dict(n_envs=2, presets=("moderate", "severe"), env_kwargs={"preset": "calm"}),
    ]
    for kw in bad:
        with pytest.raises(ValueError, match="presets|n_envs"):
            check_config(TrainConfig(env_id=NAVIGATION_ENV, **kw))


@pytest.mark.slow
@needs_sb3
def test_train_with_two_presets_writes_both_ranks(tmp_path):
    """A tiny 2-env run with a preset each: both ranks' monitors, both presets validated."""
    out = tmp_path / "run"
    main(["train", "--algo", "ppo", "--timesteps", "32", "--n-envs", "2", "--presets", "calm",
          "moderate", "--max-episode-steps", "8", "--eval-freq", "32", "--eval-episodes", "1",
          "--checkpoint-freq", "1000", "--hyperparams", '{"n_steps": 16, "batch_size": 16}',
          "--no-progress-bar", "--out", str(out)])  # fmt: skip
    cfg = json.loads((out / "config.json").read_text())
    assert cfg["presets"] == ["calm", "moderate"]
    assert cfg["env_kwargs_full"]["preset"] == "'calm'"
    assert sorted(p.name for p in (out / "monitor").glob("*.monitor.csv")) == [
        "0.monitor.csv",
        "1.monitor.csv",
    ]
    ev = np.load(out / "eval" / "evaluations.npz")
    assert ev["results"].shape == (1, 2)


def test_setpoint_bases_are_agents_of_their_env():
    from agents.residual import SETPOINT_BASES
    from agents.tasks import task

    nav = task(NAVIGATION_ENV).agents
    assert set(SETPOINT_BASES) <= set(RESIDUAL_BASES_BY_ENV[NAVIGATION_ENV])
    assert set(SETPOINT_BASES.values()) <= set(nav)


def test_setpoints_from_the_residual():
    """U_d = U_0 max(0, 1 + beta r_0), chi_d = beta (pi / 6) r_1, r clipped to [-1, 1]."""
    from agents.residual import COURSE_SPAN, SetpointComposer

    env = _nav()
    c = SetpointComposer("straight-setpoint", env, 0.5)
    u0 = env.unwrapped.navigation.target_speed
    assert c.speed0 == u0 == 2.0 and COURSE_SPAN == pytest.approx(np.pi / 6)
    speed, course = c.setpoints(np.array([-0.5, 0.4]))
    assert speed == pytest.approx(0.75 * u0) and course == pytest.approx(0.5 * np.pi / 6 * 0.4)
    speed, course = c.setpoints(np.array([3.0, -7.0]))  # clipped to [-1, 1]
    assert speed == pytest.approx(1.5 * u0) and course == pytest.approx(-0.5 * np.pi / 6)
    assert SetpointComposer("straight-setpoint", env, 2.0).setpoints(np.array([-1.0, 0]))[0] == 0
    with pytest.raises(RuntimeError, match="before observe"):
        c.command(np.zeros(2))
    with pytest.raises(ValueError, match="base must be one of"):
        SetpointComposer("straight", env, 0.5)
    # straight-speed: one action, the speed; the course stays on the channel's axis
    s = SetpointComposer("straight-speed", env, 0.25)
    assert (s.n_policy, s.n_act) == (1, 2)
    assert s.setpoints(np.array([-1.0])) == (pytest.approx(0.75 * u0), 0.0)
    assert s.setpoints(np.array([9.0])) == (pytest.approx(1.25 * u0), 0.0)
    with pytest.raises(ValueError):
        s.setpoints(np.zeros(2))


@pytest.mark.slow
def test_held_setpoints_are_tracked():
    """A constant residual holds the speed U_d and the LOS offset Delta tan(chi_d) in calm ice."""
    from agents.residual import SetpointComposer

    env = ResidualAction(_nav(max_episode_steps=520), "straight-setpoint", 0.5)
    comp = env.composer
    assert isinstance(comp, SetpointComposer)
    lookahead = comp.base.nav.lookahead
    for act in ([-0.6, 0.0], [0.0, 0.5]):
        speed_d, course_d = comp.setpoints(np.array(act))
        env.reset(seed=3)
        speeds, offsets = [], []
        for _ in range(520):  # the LOS offset settles in ~5 Delta / U (overshoot once)
            _, _, term, trunc, info = env.step(np.array(act, np.float32))
            speeds.append(info["speed"])
            offsets.append(info["channel_offset"])
            assert not term
        if act[0] != 0.0:  # the speed held
            assert abs(np.mean(speeds[-60:]) - speed_d) < 0.05 * speed_d
        else:  # the offset held
            want = lookahead * np.tan(course_d)
            assert abs(np.mean(offsets[-40:]) - want) < 0.15 * abs(want) + 2.0
