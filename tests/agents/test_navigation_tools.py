"""``iceship evaluate`` and ``iceship benchmark`` on PackIceNavigation-v0, and its baselines."""

import json

import gymnasium as gym
import numpy as np
import pytest

import iceship_env  # noqa: F401
from agents.cli import main
from agents.navigation import Planner, Straight, make_policy
from agents.navigation_task import NAVIGATION_METRIC_KEYS, navigation_metrics
from agents.tasks import task, task_of_env
from iceship_env.navigation import PackIceNavigationEnv


def test_the_task_is_registered():
    t = task("PackIceNavigation-v0")
    assert t.agents == ("straight", "planner") and not t.takes_mooring
    assert task_of_env(PackIceNavigationEnv()).env_id == "PackIceNavigation-v0"
    env = gym.make("PackIceNavigation-v0")
    assert isinstance(make_policy("straight", env), Straight)
    assert isinstance(make_policy("planner", env), Planner)
    with pytest.raises(ValueError, match="unknown navigation agent"):
        make_policy("course-keeper", env)


def test_the_metrics_of_a_history():
    h = {k: np.array(v, dtype=float) for k, v in {
        "t": [1.0, 2.0], "x": [3.0, 6.0], "y": [4.0, 4.0], "goal_x": [1.0, -1.0],
        "channel_offset": [4.0, -6.0], "speed": [1.0, 2.0], "ice_force": [1e5, 3e5],
        "hull_load_peak": [2e5, 5e5], "ice_work": [1e6, 2e6], "ice_impulse": [1e5, 3e5],
        "energy": [1e6, 1e6], "propeller": [0.5, 0.5], "rudder": [0.0, 0.0],
        "reward": [0.0, 0.0]}.items()}  # fmt: skip
    m = navigation_metrics(h, (0.0, 0.0), 5.0, 1.0, True, "goal")
    assert list(m)[: len(NAVIGATION_METRIC_KEYS)] == list(NAVIGATION_METRIC_KEYS)
    assert m["success"] and m["time_s"] == 2.0 and m["path_length_m"] == pytest.approx(8.0)
    assert m["collision_impulse_kNs"] == pytest.approx(400.0)
    assert m["mean_ice_force_kN"] == pytest.approx(200.0)
    assert m["max_ice_force_kN"] == pytest.approx(300.0)
    assert m["ice_work_MJ"] == pytest.approx(3.0) and m["peak_hull_load_kN"] == 500.0
    assert m["max_channel_offset_m"] == 6.0
    assert not navigation_metrics(h, (0.0, 0.0), 5.0, 1.0, True, "stuck")["success"]


@pytest.mark.parametrize("agent", ["straight", "planner"])
def test_the_baselines_are_deterministic_and_under_way(agent):
    runs = []
    for _ in range(2):
        env = gym.make("PackIceNavigation-v0", preset="calm")
        pol = make_policy(agent, env)
        pol.reset()
        obs, _ = env.reset(seed=4)
        acts = []
        for _ in range(12):
            a = pol(obs)
            acts.append(a)
            obs, *_, info = env.step(a)
        runs.append((np.array(acts), info["eta"]))
    assert np.array_equal(runs[0][0], runs[1][0]) and np.array_equal(runs[0][1], runs[1][1])
    assert runs[0][0][:, 0].min() > 0.5 and info["speed"] > 0.05  # getting under way


def test_benchmark_a_navigation(tmp_path):
    out = tmp_path / "bm"
    rc = main(["benchmark", "--env", "PackIceNavigation-v0", "--agent", "straight", "planner",
               "--preset", "calm", "--episodes", "2", "--duration", "3", "--jobs", "1",
               "--out", str(out), "--quiet"])  # fmt: skip
    assert rc == 0
    table = json.loads((out / "benchmark.json").read_text())
    for agent in ("straight", "planner"):
        cell = table["none"][agent]["calm"]
        assert cell["n_episodes"] == 2 and cell["survival_rate"] == 0.0  # no goal in 3 s
        for k in task("PackIceNavigation-v0").benchmark_keys:
            assert k in cell
    paired = table["none"]["planner"]["calm"]["paired_vs_straight"]
    assert paired["n_episodes"] == 2 and "ice_work_MJ" in paired
    assert "paired_vs_straight" not in table["none"]["straight"]["calm"]
    md = (out / "benchmark.md").read_text()
    assert "ice_work_MJ" in md and "Paired by seed against straight" in md


def test_evaluate_a_navigation(tmp_path):
    out = tmp_path / "ev"
    rc = main(["evaluate", "--env", "PackIceNavigation-v0", "--agent", "planner",
               "--preset", "calm", "--episodes", "1", "--max-steps", "3", "--out", str(out),
               "--quiet"])  # fmt: skip
    assert rc == 0
    m = json.loads((out / "metrics.json").read_text())
    assert m["config"]["env"] == "PackIceNavigation-v0"
    assert set(NAVIGATION_METRIC_KEYS) <= set(m["episodes"][0])
    assert (out / "track.png").exists() and (out / "passage.png").exists()


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_the_hyperparameters_name_the_env_and_a_dict_policy(algo):
    from pathlib import Path

    yaml = pytest.importorskip("yaml")
    path = Path(__file__).resolve().parents[2] / "hyperparams" / f"navigation_{algo}.yml"
    hp = yaml.safe_load(path.read_text())["PackIceNavigation-v0"]
    assert hp["policy"] == "MultiInputPolicy" and hp["n_timesteps"] >= 2e5
    PackIceNavigationEnv(**hp["env_kwargs"])  # the kwargs make the env
