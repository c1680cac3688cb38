"""``iceship evaluate`` and ``iceship benchmark`` on PackIceTransit-v0 (``--env``), short."""

import json

import pytest

from agents.cli import ENV_IDS, main
from agents.tasks import TRANSIT_METRIC_KEYS, task, task_of_env


def test_the_cli_knows_the_registry():
    import agents.tasks
    from agents.evaluate import CLASSICAL

    assert ENV_IDS == agents.tasks.ENV_IDS
    assert task("PackIceShip-v0").agents == CLASSICAL
    assert task("PackIceTransit-v0").default_agent == "course-keeper"
    assert task("PackIceShip-v0").takes_mooring and not task("PackIceTransit-v0").takes_mooring
    with pytest.raises(ValueError, match="env must be one of"):
        task("CartPole-v1")


def test_evaluate_a_transit(tmp_path):
    out = tmp_path / "ev"
    rc = main(["evaluate", "--env", "PackIceTransit-v0", "--preset", "calm", "--episodes", "1",
               "--max-steps", "3", "--out", str(out), "--quiet"])  # fmt: skip
    assert rc == 0
    m = json.loads((out / "metrics.json").read_text())
    assert m["agent"] == "course-keeper" and m["config"]["env"] == "PackIceTransit-v0"
    ep = m["episodes"][0]
    assert set(TRANSIT_METRIC_KEYS) <= set(ep) and set(m["mean"]) == set(TRANSIT_METRIC_KEYS)
    assert ep["length_s"] == 3.0 and ep["propulsion_energy_MJ"] > 0
    assert 1.5 <= ep["conditions"]["commanded_speed"] <= 2.5  # the calm preset's
    assert (out / "track.png").exists() and (out / "passage.png").exists()
    header = (out / "metrics.csv").read_text().splitlines()[0].split(",")
    assert header[2:-1] == list(TRANSIT_METRIC_KEYS)


def test_benchmark_a_transit(tmp_path):
    out = tmp_path / "bm"
    rc = main(["benchmark", "--env", "PackIceTransit-v0", "--preset", "calm", "--episodes",
               "2", "--duration", "2", "--jobs", "1", "--out", str(out), "--quiet"])  # fmt: skip
    assert rc == 0
    table = json.loads((out / "benchmark.json").read_text())
    cell = table["none"]["course-keeper"]["calm"]
    assert cell["n_episodes"] == 2 and cell["survival_rate"] == 1.0
    for k in task("PackIceTransit-v0").benchmark_keys:
        assert k in cell
    assert cell["score_mean"] == pytest.approx(
        sum(e["episode_return"] for e in cell["episodes"]) / 2
    )
    assert [e["seed"] for e in cell["episodes"]] == [2**31, 2**31 + 1]
    assert "mean_speed_mps" in (out / "benchmark.md").read_text()


@pytest.mark.parametrize(
    "argv, says",
    [
        (["--agent", "baseline"], "does not act in PackIceTransit-v0"),
        (["--terminate-radius", "5"], "--terminate-radius"),
    ],
)
def test_station_keeping_settings_are_refused(argv, says, capsys):
    rc = main(["evaluate", "--env", "PackIceTransit-v0", "--episodes", "1", "--max-steps", "1",
               "--quiet", *argv])  # fmt: skip
    assert rc == 2 and says in capsys.readouterr().err


def test_an_env_finds_its_task():
    import gymnasium as gym

    import iceship_env  # noqa: F401
    from iceship_env.transit import PackIceTransitEnv

    assert task_of_env(PackIceTransitEnv()).env_id == "PackIceTransit-v0"
    assert task_of_env(gym.make("PackIceShip-v0")).env_id == "PackIceShip-v0"
